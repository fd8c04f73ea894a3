"""Import contracts: the package's core never loads jsbsim or matplotlib; the law imports no simulator."""

import subprocess
import sys


def _loaded_after(stmt):
    code = f"import sys; {stmt}; print(','.join(sorted(m for m in sys.modules if m.split('.')[0] in "
    code += "('jsbsim', 'matplotlib', 'filterpy', 'scipy'))))"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout


def test_import_package_loads_neither_jsbsim_nor_matplotlib():
    loaded = _loaded_after("import pncag_fdm")
    assert "jsbsim" not in loaded and "matplotlib" not in loaded


def test_guidance_and_point_mass_do_not_load_simulators():
    loaded = _loaded_after(
        "import pncag_fdm.guidance, pncag_fdm.guidance.pncag2d, pncag_fdm.guidance.law, "
        "pncag_fdm.dynamics.point_mass, pncag_fdm.simulation, pncag_fdm.metrics, pncag_fdm.cli"
    )
    assert "jsbsim" not in loaded and "matplotlib" not in loaded


def test_only_the_fdm_package_imports_jsbsim():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "pncag_fdm"
    offenders = [
        str(p.relative_to(root))
        for p in root.rglob("*.py")
        if "import jsbsim" in p.read_text() and p.relative_to(root).parts[0] != "fdm"
    ]
    assert offenders == []
