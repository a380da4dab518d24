"""Magic Formula 5.2 (tvda_mj.physics.mf52) against its own closed forms, on the Sedan tyre."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tvda_mj.physics import mf52
from tvda_mj.physics.tir import read_tir

DATA = Path(__file__).resolve().parent / "data"

# Combined-slip and moment coefficients the Sedan file lacks: plausible MF 5.2 magnitudes,
# chosen for these tests (not a measured tyre).
COMBINED_X = {"RBX1": 12.0, "RBX2": 10.0, "RCX1": 1.0, "REX1": -0.4, "REX2": -0.5,
              "RHX1": 0.002}
COMBINED_Y = {"RBY1": 10.0, "RBY2": 8.0, "RBY3": 0.002, "RCY1": 1.05, "REY1": 0.3,
              "REY2": 0.0, "RHY1": 0.01, "RHY2": 0.01, "RVY1": 0.05, "RVY2": 0.001,
              "RVY3": 0.2, "RVY4": 90.0, "RVY5": 1.9, "RVY6": 24.0}
MOMENTS = {"SSZ1": 0.02, "SSZ2": 0.01, "SSZ3": 0.5, "SSZ4": -0.1}
OVERTURNING = {"QSX1": 0.01, "QSX2": 0.5, "QSX3": 0.05}


@pytest.fixture(scope="module")
def sedan():
    return read_tir(DATA / "Sedan_Pac02Tire.tir")


@pytest.fixture(scope="module")
def full(sedan):
    return (sedan.with_values("LONGITUDINAL_COEFFICIENTS", COMBINED_X)
            .with_values("LATERAL_COEFFICIENTS", COMBINED_Y)
            .with_values("ALIGNING_COEFFICIENTS", MOMENTS)
            .with_values("OVERTURNING_COEFFICIENTS", OVERTURNING))


def _no_shifts(t):
    return (t.with_values("LONGITUDINAL_COEFFICIENTS", {"PHX1": 0, "PHX2": 0, "PVX1": 0, "PVX2": 0})
            .with_values("LATERAL_COEFFICIENTS", {k: 0 for k in
                         ("PHY1", "PHY2", "PHY3", "PVY1", "PVY2", "PVY3", "PVY4")}))


def _closed_form(x, B, C, D, E):
    return D * math.sin(C * math.atan(B * x - E * (B * x - math.atan(B * x))))


def test_pure_longitudinal_equals_closed_form_at_nominal_load(sedan):
    t = _no_shifts(sedan)
    Fz = t.fnomin * t["LFZO"]                      # dfz = 0
    C, D = t["PCX1"], t["PDX1"] * Fz
    B = Fz * t["PKX1"] / (C * D)
    for k in (-0.3, -0.05, 0.01, 0.08, 0.5):
        E = t["PEX1"] * (1 - t["PEX4"] * math.copysign(1, k))
        assert mf52.fx_pure(t, k, Fz) == pytest.approx(_closed_form(k, B, C, D, E), rel=1e-12)


def test_pure_lateral_equals_closed_form_at_nominal_load(sedan):
    t = _no_shifts(sedan)
    Fz0p = t.fnomin * t["LFZO"]
    Fz = Fz0p
    C, D = t["PCY1"], t["PDY1"] * Fz
    Ky = t["PKY1"] * Fz0p * math.sin(2 * math.atan(Fz / (t["PKY2"] * Fz0p)))
    B = Ky / (C * D)
    for a in np.radians([-20, -4, 1, 6, 15]):
        E = t["PEY1"] * (1 - t["PEY3"] * math.copysign(1, a))
        assert mf52.fy_pure(t, a, Fz) == pytest.approx(_closed_form(a, B, C, D, E), rel=1e-12)


@pytest.mark.parametrize("Fz", [2500.0, 4850.0, 7000.0])
def test_cornering_stiffness_at_zero_slip_equals_ky(sedan, Fz):
    Fz0p = sedan.fnomin * sedan["LFZO"]
    Ky = sedan["PKY1"] * Fz0p * math.sin(2 * math.atan(Fz / (sedan["PKY2"] * Fz0p)))
    dfz = (Fz - Fz0p) / Fz0p
    a0 = -(sedan["PHY1"] + sedan["PHY2"] * dfz)   # alpha where alpha_y = 0
    h = 1e-6
    slope = (mf52.fy_pure(sedan, a0 + h, Fz) - mf52.fy_pure(sedan, a0 - h, Fz)) / (2 * h)
    assert slope == pytest.approx(Ky, rel=1e-6)
    assert mf52.cornering_stiffness(sedan, Fz) == pytest.approx(Ky, rel=1e-12)


@pytest.mark.parametrize("Fz", [2500.0, 4850.0, 7000.0])
def test_longitudinal_slip_stiffness_equals_kx(sedan, Fz):
    Fz0p = sedan.fnomin * sedan["LFZO"]
    dfz = (Fz - Fz0p) / Fz0p
    Kx = Fz * (sedan["PKX1"] + sedan["PKX2"] * dfz) * math.exp(sedan["PKX3"] * dfz)
    k0 = -(sedan["PHX1"] + sedan["PHX2"] * dfz)
    h = 1e-7
    slope = (mf52.fx_pure(sedan, k0 + h, Fz) - mf52.fx_pure(sedan, k0 - h, Fz)) / (2 * h)
    assert slope == pytest.approx(Kx, rel=1e-6)
    assert mf52.slip_stiffness(sedan, Fz) == pytest.approx(Kx, rel=1e-12)


def test_iso_w_sign_positive_slip_angle_gives_negative_side_force(sedan):
    assert mf52.fy_pure(sedan, math.radians(3), 4000.0) < 0 < mf52.fx_pure(sedan, 0.05, 4000.0)


@pytest.mark.parametrize("Fz", [2500.0, 4850.0, 7000.0])
def test_sedan_longitudinal_peak_between_5_and_20_percent_and_falls_beyond(sedan, Fz):
    k_peak, f_peak = mf52.peak_longitudinal_slip(sedan, Fz)
    assert 0.05 < k_peak < 0.20
    beyond = np.linspace(k_peak, 1.0, 200)
    fx = mf52.fx_pure(sedan, beyond, Fz)
    assert np.all(np.diff(fx) < 0) and fx[-1] < 0.95 * f_peak


# (at 7000 N, 1.8 times the scaled nominal load, the Sedan's lateral peak moves out to 12.3 deg)
@pytest.mark.parametrize("Fz", [2500.0, 4000.0, 4850.0])
def test_sedan_lateral_peak_between_3_and_12_deg_and_falls_beyond(sedan, Fz):
    a_peak, f_peak = mf52.peak_slip_angle(sedan, Fz)
    assert 3.0 < math.degrees(a_peak) < 12.0
    fy = mf52.fy_pure(sedan, np.linspace(a_peak, math.radians(30), 200), Fz)
    assert np.all(np.diff(np.abs(fy)) < 0) and abs(fy[-1]) < abs(f_peak)


def test_combined_fy_at_zero_kappa_equals_pure_fy(full):
    a = np.radians(np.linspace(-15, 15, 31))
    np.testing.assert_allclose(mf52.combined(full, 0.0, a, 4000.0, 0.02).Fy,
                               mf52.fy_pure(full, a, 4000.0, 0.02), rtol=1e-12, atol=1e-9)


def test_combined_fx_at_zero_alpha_equals_pure_fx(full):
    k = np.linspace(-0.3, 0.3, 31)
    np.testing.assert_allclose(mf52.combined(full, k, 0.0, 4000.0).Fx,
                               mf52.fx_pure(full, k, 4000.0), rtol=1e-12, atol=1e-9)


def test_lateral_force_falls_as_kappa_grows(full):
    t = full.with_values("LATERAL_COEFFICIENTS", {"RVY1": 0, "RVY2": 0, "RVY3": 0})  # SVyk = 0
    k = np.linspace(0.0, 1.0, 101)
    fy = np.abs(mf52.combined(t, k, math.radians(4), 4000.0).Fy)
    assert np.all(np.diff(fy) < 0) and fy[-1] < 0.5 * fy[0]


def test_longitudinal_force_falls_as_alpha_grows(full):
    a = np.radians(np.linspace(0.0, 20.0, 101))
    fx = mf52.combined(full, 0.08, a, 4000.0).Fx
    assert np.all(np.diff(fx) < 0) and fx[-1] < 0.7 * fx[0]


def test_combined_slip_without_r_coefficients_has_no_interaction(sedan):
    r = mf52.combined(sedan, 0.1, math.radians(5), 4000.0)
    assert (r.Fx, r.Fy) == (mf52.fx_pure(sedan, 0.1, 4000.0),
                            mf52.fy_pure(sedan, math.radians(5), 4000.0))


@pytest.mark.parametrize("which", ["x", "y"])
def test_half_road_friction_halves_the_peak_force(sedan, which):
    peak = mf52.peak_longitudinal_slip if which == "x" else mf52.peak_slip_angle
    _, f1 = peak(sedan, 4000.0, mu_road=1.0)
    _, f05 = peak(sedan, 4000.0, mu_road=0.5)
    assert f05 == pytest.approx(0.5 * f1, rel=1e-4)


def test_road_friction_keeps_the_slip_stiffness(sedan):
    h = 1e-7
    k0 = -sedan["PHX1"] - sedan["PHX2"] * (4000.0 / (sedan.fnomin * sedan["LFZO"]) - 1)
    s = [(mf52.fx_pure(sedan, k0 + h, 4000.0, mu_road=mu)
          - mf52.fx_pure(sedan, k0 - h, 4000.0, mu_road=mu)) / (2 * h) for mu in (1.0, 0.3)]
    assert s[1] == pytest.approx(s[0], rel=1e-6)


def test_mirrored_tyre_forces_are_the_mirror_image(full):
    right = mf52.for_side(full, left=False)
    k = np.linspace(-0.2, 0.2, 9)[:, None]
    a = np.radians(np.linspace(-12, 12, 13))[None, :]
    g = 0.03
    L = mf52.combined(full, k, -a, 4500.0, -g)
    R = mf52.combined(right, k, a, 4500.0, g)
    np.testing.assert_allclose(R.Fy, -L.Fy, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(R.Fx, L.Fx, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(R.Mz, -L.Mz, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(R.Mx, -L.Mx, rtol=1e-12, atol=1e-9)


def test_mirroring_changes_only_the_asymmetric_terms(sedan):
    right = mf52.for_side(sedan, left=False)
    assert right.tyre_side == "RIGHT" and mf52.for_side(sedan, left=True) is sedan
    assert right["PHY1"] == -sedan["PHY1"] and right["PHY3"] == sedan["PHY3"]
    assert mf52.for_side(right, left=True).sections == sedan.sections | {
        "MODEL": sedan.sections["MODEL"] | {"TYRESIDE": "LEFT"}}


def test_symmetric_tyre_is_its_own_mirror(sedan):
    sym = sedan.with_values("LATERAL_COEFFICIENTS", {"PHY1": 0, "PHY2": 0, "PVY1": 0, "PVY2": 0,
                                                     "PEY3": 0})
    a = np.radians(np.linspace(-15, 15, 31))
    np.testing.assert_allclose(mf52.fy_pure(mf52.for_side(sym, left=False), a, 4000.0),
                               mf52.fy_pure(sym, a, 4000.0), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(mf52.fy_pure(sym, a, 4000.0), -mf52.fy_pure(sym, -a, 4000.0),
                               rtol=1e-12, atol=1e-9)


def test_aligning_moment_restores_and_has_a_pure_slip_closed_form(sedan):
    a = math.radians(2.0)
    t = _no_shifts(sedan).with_values("ALIGNING_COEFFICIENTS",
                                      {"QHZ1": 0, "QHZ2": 0, "QDZ6": 0, "QDZ7": 0, "QEZ4": 0})
    Fz = t.fnomin * t["LFZO"]
    Bt, Ct, Et = t["QBZ1"], t["QCZ1"], t["QEZ1"]
    Dt = Fz * t["QDZ1"] * t.unloaded_radius / t.fnomin
    trail = Dt * math.cos(Ct * math.atan(Bt * a - Et * (Bt * a - math.atan(Bt * a)))) * math.cos(a)
    mz = mf52.mz_pure(t, a, Fz)
    assert mz == pytest.approx(-trail * mf52.fy_pure(t, a, Fz), rel=1e-12) and mz > 0


def test_combined_mz_at_zero_kappa_equals_pure_mz(full):
    t = full.with_values("ALIGNING_COEFFICIENTS", {k: 0 for k in MOMENTS})  # no s Fx term
    a = np.radians(np.linspace(-10, 10, 21))
    np.testing.assert_allclose(mf52.combined(t, 0.0, a, 4000.0).Mz,
                               mf52.mz_pure(t, a, 4000.0), rtol=1e-10, atol=1e-9)


def test_combined_mz_adds_the_fx_moment_arm(full):
    t0 = full.with_values("ALIGNING_COEFFICIENTS", {k: 0 for k in MOMENTS})
    t = t0.with_values("ALIGNING_COEFFICIENTS", {"SSZ1": 0.02})
    r0, r = mf52.combined(t0, 0.1, 0.0, 4000.0), mf52.combined(t, 0.1, 0.0, 4000.0)
    assert r.Mz - r0.Mz == pytest.approx(0.02 * t.unloaded_radius * r.Fx, rel=1e-12)


def test_rolling_resistance_moment_opposes_forward_rolling(sedan):
    t = sedan.with_values("ROLLING_COEFFICIENTS", {"QSY1": 0.01})
    assert mf52.combined(t, 0.0, 0.0, 4000.0).My == pytest.approx(-0.01 * 4000.0 * 0.344)
    assert mf52.combined(sedan, 0.0, 0.0, 4000.0).My == 0.0


def test_wheel_off_the_ground_gives_no_force(full):
    r = mf52.combined(full, 0.1, 0.1, np.array([0.0, -100.0]))
    assert all(np.all(v == 0) for v in r)


# --- camber and combined slip on the project's tyre, against the MF 5.2 formulas ---------
# The MF 5.2 (PAC2002) equations of Pacejka, Tire and Vehicle Dynamics (section 4.3.2) in
# the form MF-Tyre 5.2 evaluates them, written out with the numbers of
# TVDa_Sedan_combined.tir: the slip angle alpha itself where later editions write
# alpha* = tan(alpha) (4e-4 relative apart at the angles used here); every scaling factor
# of the file is 1 but LFZO = 0.81; no RBX3 / RBY4 (MF 6.1 terms); RHX1, RHY1-2, RBY3 and
# RVY1-6 are 0 in the file, so the weighting functions' shifts and S_Vyk vanish.

def _combined_tyre():
    from tvda_mj.resources import tires_dir

    tir = read_tir(tires_dir() / "TVDa_Sedan_combined.tir")
    assert tir.tyre_side == "LEFT" and tir["LFZO"] == 0.81  # the values written out below
    return tir


def _load_increment(tir, fz):
    fz0p = tir.fnomin * tir["LFZO"]
    return fz0p, (fz - fz0p) / fz0p


def test_camber_scales_the_cornering_stiffness_by_one_minus_pky3_gamma():
    """K_y(gamma) = PKY1 F_z0' sin(2 atan(F_z / (PKY2 F_z0'))) (1 - PKY3 |gamma|):
    at 3 deg the file's PKY3 = -0.024778 raises |K_y| by 0.13 %."""
    tir = _combined_tyre()
    fz, gamma = 3000.0, math.radians(3.0)
    fz0p, _ = _load_increment(tir, fz)
    ky = (-21.92 * fz0p * math.sin(2.0 * math.atan(fz / (2.0012 * fz0p)))
          * (1.0 + 0.024778 * gamma))
    assert mf52.cornering_stiffness(tir, fz, gamma) == pytest.approx(ky, rel=1e-12)


def test_camber_side_force_is_the_mf52_formula_at_one_point():
    """F_y0 at F_z = 3000 N, alpha = 2 deg, gamma = 3 deg, every camber term of the file
    written out: S_Hy's PHY3, S_Vy's PVY3 + PVY4 dfz, mu_y's PDY3 gamma^2, E_y's
    PEY3 + PEY4 gamma, K_y's PKY3 |gamma|. The reference (mf52.fy_pure, mf52.combined at
    kappa = 0) and the car's scalar form (mf52_step.forces) give it to 1e-12; camber moves
    F_y0 by 6.7 % here (asserted > 5 %), so the terms are not negligible at this point."""
    from tvda_mj.physics import mf52_step

    tir = _combined_tyre()
    fz, alpha, gamma = 3000.0, math.radians(2.0), math.radians(3.0)
    fz0p, dfz = _load_increment(tir, fz)

    def fy0(g):
        shy = (0.0026747 + 8.9094e-5 * dfz) + 0.031415 * g
        svy = fz * ((0.037318 - 0.010049 * dfz) + (-0.32931 - 0.69553 * dfz) * g)
        ky = -21.92 * fz0p * math.sin(2.0 * math.atan(fz / (2.0012 * fz0p))) \
            * (1.0 + 0.024778 * abs(g))
        mu_y = (1.0489 - 0.18033 * dfz) * (1.0 + 2.8821 * g ** 2)
        c_y, d_y = 1.3507, mu_y * fz
        a_y = alpha + shy
        e_y = min((-0.0074722 - 0.0063208 * dfz)
                  * (1.0 - (-9.9935 - 760.14 * g) * math.copysign(1.0, a_y)), 1.0)
        return _closed_form(a_y, ky / (c_y * d_y), c_y, d_y, e_y) + svy

    expected = fy0(gamma)
    assert abs(expected - fy0(0.0)) > 0.05 * abs(fy0(0.0))
    assert float(mf52.fy_pure(tir, alpha, fz, gamma)) == pytest.approx(expected, rel=1e-12)
    assert float(mf52.combined(tir, 0.0, alpha, fz, gamma).Fy) == \
        pytest.approx(expected, rel=1e-12)
    row = mf52_step.coefficient_row(tir, True)
    assert mf52_step.forces(row, 0.0, alpha, fz, gamma, 1.0)[1] == \
        pytest.approx(expected, rel=1e-12)


def _weighting(x, b, c, e):
    """cos(C atan(B x - E (B x - atan(B x)))), the numerator of G (the shift is 0)."""
    return math.cos(c * math.atan(b * x - e * (b * x - math.atan(b * x))))


def test_the_longitudinal_weighting_g_xa_is_the_mf52_formula_at_one_point():
    """G_xa = F_x / F_x0 at kappa = 0.05, alpha = 4 deg, F_z = 5000 N:
    cos(C_xa atan(B_xa alpha - E_xa (B_xa alpha - atan(B_xa alpha)))) (S_Hxa = RHX1 = 0, so
    the denominator is 1), B_xa = RBX1 cos(atan(RBX2 kappa)), C_xa = RCX1,
    E_xa = REX1 + REX2 dfz, with the file's fitted values; mf52.combined and mf52_step."""
    from tvda_mj.physics import mf52_step

    tir = _combined_tyre()
    kappa, alpha, fz = 0.05, math.radians(4.0), 5000.0
    _, dfz = _load_increment(tir, fz)
    b_xa = 19.6086 * math.cos(math.atan(21.3016 * kappa))
    g_xa = _weighting(alpha, b_xa, 0.9937, -0.182033 + 0.790418 * dfz)
    assert 0.5 < g_xa < 0.95  # a real reduction at this point
    pure = float(mf52.fx_pure(tir, kappa, fz))
    assert float(mf52.combined(tir, kappa, alpha, fz).Fx) == pytest.approx(g_xa * pure,
                                                                          rel=1e-12)
    row = mf52_step.coefficient_row(tir, True)
    assert mf52_step.forces(row, kappa, alpha, fz, 0.0, 1.0)[0] == \
        pytest.approx(g_xa * pure, rel=1e-12)


def test_the_lateral_weighting_g_yk_is_the_mf52_formula_at_one_point():
    """G_yk = F_y / F_y0 at kappa = 0.1, alpha = 3 deg, F_z = 5000 N:
    cos(C_yk atan(B_yk kappa - E_yk (B_yk kappa - atan(B_yk kappa)))) (S_Hyk = RHY1 + RHY2
    dfz = 0), B_yk = RBY1 cos(atan(RBY2 (alpha - RBY3))), C_yk = RCY1,
    E_yk = REY1 + REY2 dfz; S_Vyk = 0 (RVY1-6 = 0), so F_y = G_yk F_y0."""
    from tvda_mj.physics import mf52_step

    tir = _combined_tyre()
    kappa, alpha, fz = 0.1, math.radians(3.0), 5000.0
    _, dfz = _load_increment(tir, fz)
    b_yk = 28.0592 * math.cos(math.atan(20.4023 * alpha))
    g_yk = _weighting(kappa, b_yk, 1.0, -0.0110605 - 0.69444 * dfz)
    assert 0.3 < g_yk < 0.95
    pure = float(mf52.fy_pure(tir, alpha, fz))
    assert float(mf52.combined(tir, kappa, alpha, fz).Fy) == pytest.approx(g_yk * pure,
                                                                          rel=1e-12)
    row = mf52_step.coefficient_row(tir, True)
    assert mf52_step.forces(row, kappa, alpha, fz, 0.0, 1.0)[1] == \
        pytest.approx(g_yk * pure, rel=1e-12)
