"""Platform files: gtmr's TOML schema and PX4 geometry files."""

import math
import os
import subprocess
import sys
from pathlib import Path

import gtmr_core
import numpy as np
import pytest
from gtmr_core.io import load_platform

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_px4_and_own_toml_describe_the_same_hexarotor():
    own = load_platform(EXAMPLES / "hexa_explicit.toml")
    gen = load_platform(EXAMPLES / "hexa_tilted.toml")
    px4 = load_platform(EXAMPLES / "px4_hex_tilted.toml")
    for p in (own, px4):
        np.testing.assert_allclose(gtmr_core.force_matrix(p), gtmr_core.force_matrix(gen), atol=1e-15)
        np.testing.assert_allclose(gtmr_core.moment_matrix(p), gtmr_core.moment_matrix(gen), atol=1e-15)
    expected = gtmr_core.make_gtmr(
        6, math.radians(33), math.radians(2), arm_length=0.25, kappa=0.016, u_max=4.905, mass=1.5
    )
    np.testing.assert_allclose(gtmr_core.moment_matrix(gen), gtmr_core.moment_matrix(expected), atol=1e-15)
    assert gen.mass == 1.5 and gen.hover_force == pytest.approx(1.5 * 9.81)


def test_px4_frd_conversion(tmp_path):
    # One rotor in front (FRD x), thrust up (FRD -z), spinning CW, and one to the right (FRD +y).
    f = tmp_path / "two.toml"
    f.write_text(
        '[info]\nkey = "t"\n[rotor_default]\naxis = [0.0, 0.0, -1.0]\nCt = 2.0\nCm = 0.1\n'
        '[[rotors]]\nname = "front"\nposition = [1.0, 0.0, 0.0]\ndirection = "CW"\n'
        '[[rotors]]\nname = "right"\nposition = [0.0, 1.0, 0.5]\ndirection = "CCW"\nCt = 3.0\n'
    )
    p = load_platform(f)
    np.testing.assert_allclose(p.positions, [[1, 0, 0], [0, -1, -0.5]])
    np.testing.assert_allclose(p.axes, [[0, 0, 1], [0, 0, 1]])
    assert list(p.spins) == [1, -1]
    np.testing.assert_allclose(p.c_f, [2.0, 3.0])
    np.testing.assert_allclose(p.kappa, [0.1, 0.1])
    # Thrust up, a front rotor pitches the nose down: moment about body y (left) is -c_f l... in z-up frame
    M = gtmr_core.moment_matrix(p)
    np.testing.assert_allclose(M[:, 0], [0, -2.0, 0.1])


def test_planar_px4_hex_x_is_not_fully_actuated():
    r = gtmr_core.analyze(load_platform(EXAMPLES / "px4_hex_x.toml"), failures=1)
    assert r.rank_F == 1 and r.rank_M == 3 and not r.fully_actuated
    assert r.hoverable and r.robust1 is False


BAD = {
    "unknown_key": ("[platform]\nmas = 1.0\n[gtmr]\nrotors = 6\n", "unknown key 'mas'"),
    "missing_rotors": ("[platform]\nmass = 1.0\n", "either a [gtmr] table or [[rotors]]"),
    "missing_field": ('[[rotors]]\nposition = [1.0, 0.0, 0.0]\nspin = "cw"\n', "missing 'axis'"),
    "bad_spin": ('[[rotors]]\nposition = [1.0, 0, 0]\naxis = [0, 0, 1]\nspin = "left"\n', "spin"),
    "zero_axis": ('[[rotors]]\nposition = [1.0, 0, 0]\naxis = [0, 0, 0]\nspin = "cw"\n', "axis"),
    "nan": ("[gtmr]\nrotors = 6\nalpha = nan\n", "alpha"),
    "bad_mass": ("[platform]\nmass = -2.0\n[gtmr]\nrotors = 6\n", "mass"),
    "inertia": (
        "[platform]\ninertia = [[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n[gtmr]\nrotors = 4\n",
        "inertia",
    ),
    "px4_direction": (
        (
            '[info]\nkey = "x"\n[rotor_default]\naxis = [0.0, 0.0, -1.0]\nCt = 1.0\nCm = 0.05\n'
            '[[rotors]]\nname = "a"\nposition = [1.0, 0.0, 0.0]\ndirection = "SIDEWAYS"\n'
        ),
        "direction",
    ),
    "px4_missing": (
        '[info]\nkey = "x"\n[[rotors]]\nname = "a"\nposition = [1.0, 0.0, 0.0]\ndirection = "CW"\n',
        "missing 'axis'",
    ),
    "px4_unknown": (
        (
            '[info]\nkey = "x"\n[rotor_default]\naxis = [0.0, 0.0, -1.0]\nCt = 1.0\nCm = 0.05\n'
            '[[rotors]]\nname = "a"\nposition = [1.0, 0.0, 0.0]\ndirection = "CW"\nspeed = 3\n'
        ),
        "speed",
    ),
    "not_toml": ("this is = = not toml", "invalid TOML"),
    # The ranges of the command-line options (--alpha/--beta in [-180, 180], --rotors 1..MAX_ROTORS).
    "alpha_beyond_option": (
        "[gtmr]\nrotors = 6\nalpha = 400\n",
        "[gtmr] alpha = 400: expected a number in [-180, 180] deg",
    ),
    "beta_beyond_option": ("[gtmr]\nrotors = 6\nbeta = -181\n", "[gtmr] beta = -181: expected"),
    "huge_rotor_count": (
        "[gtmr]\nrotors = 100000\n",
        f"[gtmr] rotors = 100000: expected an integer in 1..{gtmr_core.MAX_ROTORS}",
    ),
    "int64_rotor_count": (
        "[gtmr]\nrotors = 9223372036854775807\n",
        f"expected an integer in 1..{gtmr_core.MAX_ROTORS}",
    ),
    "nested_too_deeply": (
        "[gtmr]\nrotors = 6\nalpha = " + "[" * 100000 + "]" * 100000 + "\n",
        "nested too deeply",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_files_raise_one_clear_error(tmp_path, case):
    text, needle = BAD[case]
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ValueError) as e:
        load_platform(f)
    msg = str(e.value)
    assert needle in msg and "\n" not in msg
    assert msg.startswith(f"{f}: ")


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        load_platform(tmp_path / "nope.toml")


def test_python_arrays_validation():
    with pytest.raises(ValueError, match="positions"):
        gtmr_core.Platform(np.zeros((3, 2)), np.zeros((3, 3)), [1, -1, 1])
    with pytest.raises(ValueError, match="spins"):
        gtmr_core.Platform(np.zeros((2, 3)), np.tile([0, 0, 1.0], (2, 1)), [1, 2])
    with pytest.raises(ValueError, match="u_max"):
        gtmr_core.Platform(np.zeros((2, 3)), np.tile([0, 0, 1.0], (2, 1)), [1, -1], u_max=[1.0, -1.0])
    with pytest.raises(ValueError, match="n"):
        gtmr_core.make_gtmr(0, 0.1, 0.1)
    with pytest.raises(ValueError, match="failed"):
        gtmr_core.zero_moment_polytope(gtmr_core.make_gtmr(4, 0.1, 0.1), [7])
    with pytest.raises(ValueError, match="metric"):
        gtmr_core.analyze(gtmr_core.make_gtmr(4, 0.1, 0.1), metrics=["volume"])


@pytest.mark.parametrize("command", [["analyze"], ["sweep", "--alpha", "0", "--beta", "0", "--no-plots"]])
def test_a_fifo_as_platform_is_refused_at_once(tmp_path, command):
    """Opening a FIFO for reading blocks until a writer appears: it must not be opened."""
    fifo = tmp_path / "platform.toml"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="not a regular file"):
        load_platform(fifo)
    r = subprocess.run(
        [sys.executable, "-m", "gtmr_cli", *command, "--platform", str(fifo)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert "--platform" in r.stderr and "not a regular file" in r.stderr
