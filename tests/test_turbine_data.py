"""Committed DTU 10 MW data: regeneration, the HAWC2 parsers, and the turbine constants."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from model import turbine
from model.validation import InputError

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import dtu10mw_extract as extract  # noqa: E402


def test_committed_cp_table_regenerates_from_committed_inputs():
    data = ROOT / "model" / "data"
    regenerated = extract.cp_table_text((data / "dtu10mw_blade.csv").read_text(), (data / "dtu10mw_polars.csv").read_text())
    committed = (data / "dtu10mw_cp_ct_cq.txt").read_text()
    from model.rotor import parse_rosco_table

    a, b = parse_rosco_table(regenerated), parse_rosco_table(committed)
    for key in ("cp", "ct", "cq"):
        # printed with 6 decimals: equal up to one unit in the last place
        np.testing.assert_allclose(getattr(a, key), getattr(b, key), rtol=0, atol=1.0001e-6)
    np.testing.assert_array_equal(a.tsr, b.tsr)
    np.testing.assert_array_equal(a.pitch, b.pitch)


HTC = """
begin main_body;
  name        blade1 ;
  begin c2_def;  Definition
    nsec 3 ;
    sec 1 0.0 0.0 0.0 -14.5 ;
    sec 2 -0.1 -1.0 40.0 -2.0 ;
    sec 3 -0.1 -3.0 80.0 3.0 ;
  end c2_def ;
end main_body;
"""
AE = "1\n1 3\n0.0 5.0 100.0 1 ;\n40.0 4.0 30.0 1 ;\n80.0 1.0 24.1 1 ;\n"
PC = "1 test\n2\n 1 3 24.1 A\n-180 0 0.1 0\n0 0.5 0.01 -0.1\n180 0 0.1 0\n 2 3 100 cyl\n-180 0 0.6 0\n0 0 0.6 0\n180 0 0.6 0\n"
ST = ("#1 Tower\nr m x_cg\n$1 2 flexible\n" + "0.0 8000 0 0 2.9 2.9 0 0 2.1e11 8e10 8.4 8.4 16.8 0.5 0.5 0.98 0 0 0\n"
      + "100.0 3000 0 0 2.0 2.0 0 0 2.1e11 8e10 1.3 1.3 2.6 0.5 0.5 0.34 0 0 0\n$2 2 stiff\n"
      + "0.0 1 0 0 1 1 0 0 1 1 1 1 1 1 1 1 0 0 0\n1.0 1 0 0 1 1 0 0 1 1 1 1 1 1 1 1 0 0 0\n")


def test_hawc2_parsers_on_small_files():
    c2 = extract.parse_c2_def(HTC)
    assert c2.shape == (3, 4) and c2[2, 2] == 80.0 and c2[0, 3] == -14.5
    ae = extract.parse_ae(AE)
    np.testing.assert_array_equal(ae[:, 1], [5.0, 4.0, 1.0])
    pc = extract.parse_pc(PC)
    assert [tc for tc, _ in pc] == [24.1, 100.0] and pc[0][1][1, 1] == 0.5
    st = extract.parse_st(ST)
    assert st.shape == (2, 19) and st[1, 1] == 3000 and st[0, 11] == 8.4
    blade = turbine.blade_from_text(extract.blade_table(c2, ae))
    assert blade.twist[0] == pytest.approx(math.radians(14.5), abs=1e-6) and blade.prebend[-1] == pytest.approx(3.0)
    with pytest.raises(ValueError, match="blade2"):
        extract.parse_c2_def(HTC, "blade2")


def test_committed_tables_match_published_turbine_data():
    blade = turbine.dtu10mw_blade()
    assert blade.span.size == 40 and blade.span[-1] == pytest.approx(86.366)
    assert blade.chord.max() == pytest.approx(6.20, abs=0.005)
    assert math.degrees(blade.twist[0]) == pytest.approx(14.5, abs=1e-4) and math.degrees(blade.twist[-1]) == pytest.approx(-3.43, abs=0.01)
    assert blade.prebend[-1] == pytest.approx(3.34, abs=0.01)
    polars = turbine.dtu10mw_polars()
    np.testing.assert_allclose(polars.relative_thickness, [0.241, 0.301, 0.36, 0.48, 0.6, 1.0])
    assert polars.alpha[0] == pytest.approx(-math.pi) and polars.alpha[-1] == pytest.approx(math.pi)
    t = turbine.DTU10MW()
    assert 2 * t.rotor_radius == pytest.approx(178.3, abs=0.1)
    assert t.rna_mass == pytest.approx(t.rotor_mass + t.nacelle_mass, rel=1e-9)
    assert set(turbine.SOURCES) == {f["name"] for f in turbine.describe(t)}


def test_unknown_turbine_is_named():
    with pytest.raises(InputError, match="NREL5MW"):
        turbine.get_turbine("NREL5MW")


@pytest.mark.slow
def test_extraction_from_the_wheel_reproduces_all_committed_files(tmp_path):
    """Downloads h2lib-tests (pip, PyPI) and checks every committed table (network; slow)."""
    result = subprocess.run([sys.executable, str(ROOT / "tools" / "dtu10mw_extract.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
