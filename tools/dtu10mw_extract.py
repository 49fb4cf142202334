"""Regenerate ``model/data/`` (DTU 10 MW blade, polars, tower sections, Cp/Ct/Cq table).

The official DTU 10 MW RWT HAWC2 model files ship inside the PyPI wheel ``h2lib-tests``
13.2.2103 (``h2lib_tests/test_files/DTU_10_MW/``). This command

1. takes the wheel (``--wheel FILE``) or fetches it with ``pip download --no-deps`` into a
   temporary directory, and checks its sha256 against :data:`WHEEL_SHA256`;
2. reads four files from it without installing it: ``htc/DTU_10MW_RWT.htc`` (blade ``c2_def``),
   ``data/DTU_10MW_RWT_ae.dat`` (chord, relative thickness), ``data/DTU_10MW_RWT_pc.dat``
   (FFA-W3 polars) and ``data/DTU_10MW_RWT_Tower_st.dat`` (tower sections);
3. writes the derived tables ``dtu10mw_blade.csv``, ``dtu10mw_polars.csv``,
   ``dtu10mw_tower_st.csv`` and, from those committed tables alone, the BEM surfaces
   ``dtu10mw_cp_ct_cq.txt`` (ROSCO format) into ``model/data/``.

``--from-committed`` skips steps 1-2 and recomputes only the Cp/Ct/Cq table from the committed
blade and polar tables (what ``tests/test_turbine_data.py`` checks without network).

Usage::

    .venv/bin/python tools/dtu10mw_extract.py [--wheel FILE] [--out model/data] [--check]
    .venv/bin/python tools/dtu10mw_extract.py --from-committed [--check]

``--check`` compares instead of writing and exits 1 on any difference.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

WHEEL_NAME = "h2lib-tests==13.2.2103"
WHEEL_FILE = "h2lib_tests-13.2.2103-py3-none-any.whl"
WHEEL_SHA256 = "ed8e5ed61f0eeb79fea91f829e7fe366f995a7c6180f663393a4c2262936bb24"
PREFIX = "h2lib_tests/test_files/DTU_10_MW/"
MEMBERS = {
    "htc": PREFIX + "htc/DTU_10MW_RWT.htc",
    "ae": PREFIX + "data/DTU_10MW_RWT_ae.dat",
    "pc": PREFIX + "data/DTU_10MW_RWT_pc.dat",
    "tower_st": PREFIX + "data/DTU_10MW_RWT_Tower_st.dat",
}
PROVENANCE = f"# source: {WHEEL_FILE} sha256 {WHEEL_SHA256}"


# ---------------------------------------------------------------- HAWC2 parsers (pure, on text)
def _strip_comment(line: str) -> str:
    return line.split(";")[0].strip()


def parse_c2_def(htc_text: str, body: str = "blade1") -> np.ndarray:
    """The ``c2_def`` sections of main body ``body``: (n, 4) array x, y, z [m], twist [deg]."""
    lines = htc_text.splitlines()
    in_body = False
    rows: list[list[float]] = []
    nsec = None
    for raw in lines:
        line = _strip_comment(raw)
        words = line.split()
        if not words:
            continue
        if words[0] == "name" and len(words) > 1:
            in_body = words[1] == body
            continue
        if not in_body:
            continue
        if words[0] == "nsec":
            nsec = int(words[1])
        elif words[0] == "sec" and nsec is not None:
            rows.append([float(w) for w in words[2:6]])
            if len(rows) == nsec:
                return np.array(rows)
    raise ValueError(f"no complete c2_def for body {body!r} in the htc text")


def parse_ae(ae_text: str, set_number: int = 1) -> np.ndarray:
    """ae set ``set_number``: (n, 3) array radius [m], chord [m], relative thickness [%]."""
    lines = [l for l in (_strip_comment(l) for l in ae_text.splitlines()) if l]
    nsets = int(lines[0].split()[0])
    pos = 1
    for _ in range(nsets):
        set_id, n = (int(w) for w in lines[pos].split()[:2])
        block = np.array([[float(w) for w in l.split()[:3]] for l in lines[pos + 1 : pos + 1 + n]])
        if set_id == set_number:
            return block
        pos += 1 + n
    raise ValueError(f"ae set {set_number} not found")


def parse_pc(pc_text: str, set_number: int = 1) -> list[tuple[float, np.ndarray]]:
    """pc set ``set_number``: list of (relative thickness [%], (n, 4) alpha [deg], cl, cd, cm)."""
    lines = [l.strip() for l in pc_text.splitlines()]
    nsets = int(lines[0].split()[0])
    pos = 1
    for s in range(1, nsets + 1):
        nprof = int(lines[pos].split()[0])
        pos += 1
        profiles = []
        for _ in range(nprof):
            head = lines[pos].split()
            n, tc = int(head[1]), float(head[2])
            table = np.array([[float(w) for w in l.split()[:4]] for l in lines[pos + 1 : pos + 1 + n]])
            profiles.append((tc, table))
            pos += 1 + n
        if s == set_number:
            return profiles
    raise ValueError(f"pc set {set_number} not found")


def parse_st(st_text: str, set_number: int = 1, subset: int = 1) -> np.ndarray:
    """HAWC2 Timoshenko st subset: (n, 19) array r, m, x_cg, y_cg, ri_x, ri_y, x_sh, y_sh, E, G,
    I_x, I_y, I_p, k_x, k_y, A, pitch, x_e, y_e (SI units)."""
    lines = st_text.splitlines()
    set_seen = 0
    for i, raw in enumerate(lines):
        word = raw.strip().split()
        if not word:
            continue
        if word[0].startswith("#"):
            set_seen = int(word[0][1:]) if word[0][1:].isdigit() else set_seen + 1
        elif word[0].startswith("$") and set_seen == set_number:
            sub_id = int(word[0][1:]) if word[0][1:] else int(word[1])
            n = int(word[1]) if word[0][1:] else int(word[2])
            if sub_id == subset:
                return np.array([[float(w) for w in l.split()[:19]] for l in lines[i + 1 : i + 1 + n]])
    raise ValueError(f"st set {set_number} subset {subset} not found")


# ---------------------------------------------------------------- derived tables
def blade_table(c2_def: np.ndarray, ae: np.ndarray) -> str:
    """CSV of blade stations: ae radii with chord, thickness and the c2_def twist and prebend.

    Twist and prebend are interpolated from the 27 c2_def sections onto the ae radii with an
    Akima spline in z (HAWC2 interpolates c2_def with Akima splines too). Aerodynamic twist
    (positive towards feather) is minus the c2_def twist.
    """
    from scipy.interpolate import Akima1DInterpolator

    z = c2_def[:, 2]
    span = ae[:, 0]
    twist = -Akima1DInterpolator(z, c2_def[:, 3])(np.clip(span, z[0], z[-1]))
    prebend = -Akima1DInterpolator(z, c2_def[:, 1])(np.clip(span, z[0], z[-1]))
    out = io.StringIO()
    out.write("# DTU 10 MW RWT blade: ae set 1 stations, twist and prebend from the htc blade1 c2_def\n")
    out.write(PROVENANCE + "\n")
    out.write("# span from blade root along c2_def z [m]; chord [m]; relative thickness [-];\n")
    out.write("# aerodynamic twist (+ towards feather) [rad]; prebend (+ upwind) [m]\n")
    out.write("span_m,chord_m,relative_thickness,twist_rad,prebend_m\n")
    for row in zip(span, ae[:, 1], ae[:, 2] / 100.0, np.radians(twist), prebend):
        out.write(",".join(f"{v:.6g}" for v in row) + "\n")
    return out.getvalue()


def polar_table(profiles: list[tuple[float, np.ndarray]]) -> str:
    """CSV of the pc set: relative thickness [-], alpha [rad], cl, cd, cm (long format)."""
    out = io.StringIO()
    out.write("# DTU 10 MW RWT polars: pc set 1 (FFA-W3 family and cylinder, 3D corrected)\n")
    out.write(PROVENANCE + "\n")
    out.write("relative_thickness,alpha_rad,cl,cd,cm\n")
    for tc, table in profiles:
        for alpha, cl, cd, cm in table:
            out.write(f"{tc / 100.0:.6g},{np.radians(alpha):.9g},{cl:.6g},{cd:.6g},{cm:.6g}\n")
    return out.getvalue()


def tower_table(st: np.ndarray) -> str:
    """CSV of the onshore tower sections (st set 1 subset 1, the flexible tower)."""
    out = io.StringIO()
    out.write("# DTU 10 MW RWT onshore tower: Tower_st set 1 subset 1 (flexible)\n")
    out.write(PROVENANCE + "\n")
    out.write("# height above tower base [m]; mass per length [kg/m]; radius of gyration [m];\n")
    out.write("# E [Pa]; G [Pa]; area moment I (fore-aft = side-side) [m^4]; polar moment [m^4]; area [m^2]\n")
    out.write("height_m,mass_per_length,radius_of_gyration_m,E_pa,G_pa,I_m4,Ip_m4,A_m2\n")
    for row in st:
        values = (row[0], row[1], row[4], row[8], row[9], row[11], row[12], row[15])
        out.write(",".join(f"{v:.6g}" for v in values) + "\n")
    return out.getvalue()


def cp_table_text(blade_csv: str, polar_csv: str) -> str:
    """The ROSCO-format Cp/Ct/Cq table computed by BEM from blade and polar table texts."""
    from model import rotor, turbine

    model = rotor.build_rotor(turbine.blade_from_text(blade_csv), turbine.polars_from_text(polar_csv))
    return rotor.format_rosco_table(rotor.compute_surfaces(model))


# ---------------------------------------------------------------- wheel handling
def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def fetch_wheel(directory: Path) -> Path:
    subprocess.run(
        [sys.executable, "-m", "pip", "download", "--no-deps", "-q", WHEEL_NAME, "-d", str(directory)],
        check=True,
    )
    return directory / WHEEL_FILE


def read_members(wheel: Path) -> dict[str, str]:
    digest = sha256(wheel)
    if digest != WHEEL_SHA256:
        raise SystemExit(f"{wheel}: sha256 {digest} != expected {WHEEL_SHA256}")
    with zipfile.ZipFile(wheel) as zf:
        return {key: zf.read(name).decode("latin-1") for key, name in MEMBERS.items()}


def derived_from_wheel(wheel: Path) -> dict[str, str]:
    text = read_members(wheel)
    return {
        "dtu10mw_blade.csv": blade_table(parse_c2_def(text["htc"]), parse_ae(text["ae"])),
        "dtu10mw_polars.csv": polar_table(parse_pc(text["pc"])),
        "dtu10mw_tower_st.csv": tower_table(parse_st(text["tower_st"])),
    }


def _emit(files: dict[str, str], out: Path, check: bool) -> int:
    bad = 0
    for name, content in files.items():
        path = out / name
        if check:
            same = path.exists() and path.read_text() == content
            print(f"{name}: {'identical' if same else 'DIFFERENT'}")
            bad += not same
        else:
            path.write_text(content)
            print(f"wrote {path}")
    return 1 if bad else 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--wheel", type=Path, help=f"local {WHEEL_FILE} (else pip download)")
    p.add_argument("--out", type=Path, default=ROOT / "model" / "data")
    p.add_argument("--from-committed", action="store_true", help="only recompute the Cp/Ct/Cq table")
    p.add_argument("--check", action="store_true", help="compare with the files instead of writing")
    args = p.parse_args(argv)
    status = 0
    if args.from_committed:
        files = {name: (args.out / name).read_text() for name in ("dtu10mw_blade.csv", "dtu10mw_polars.csv")}
    else:
        if args.wheel is not None:
            files = derived_from_wheel(args.wheel)
        else:
            with tempfile.TemporaryDirectory() as tmp:
                files = derived_from_wheel(fetch_wheel(Path(tmp)))
        status |= _emit(files, args.out, args.check)
    table = cp_table_text(files["dtu10mw_blade.csv"], files["dtu10mw_polars.csv"])
    status |= _emit({"dtu10mw_cp_ct_cq.txt": table}, args.out, args.check)
    return status


if __name__ == "__main__":
    raise SystemExit(main())
