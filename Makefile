# Two commands set everything up on a fresh machine (Python 3.11 and pip):
#   make demo   run the paper's scenarios headless, telemetry into runs/
#   make test   run the test suite
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench install clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

SCENARIOS := speed_principle torque_split steer_tv_minus15 steer_tv_0 steer_tv_plus15 \
             mu_split_none mu_split_tv_speed mu_split_tv_torque \
             esc_vs_tvda_none esc_vs_tvda_tv esc_vs_tvda_esc \
             engine_steer_tv_0 engine_steer_tv_minus15

demo: $(STAMP)
	$(BIN)/tvda sizing
	@for s in $(SCENARIOS); do $(BIN)/tvda run scenarios/$$s.toml --force || exit $$?; done
	$(BIN)/tvda report runs --out runs/report

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/tvda bench

clean:
	rm -rf $(VENV) runs .pytest_cache
