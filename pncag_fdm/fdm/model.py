"""Loading a JSBSim model with the pncag systems: the only place that makes an ``FGFDMExec``.

The model is one of the jsbsim wheel or one of the project's own (``aircraft/<model>/<model>.xml``
with its ``Engines/`` folder, found first; see :func:`model_file`). Neither XML carries our
system, and JSBSim cannot add one to a loaded model, so :func:`load_model` loads a wrapper: the
model's ``<model>.xml`` with its ``<output>`` elements removed (no files are ever written) and
the ``<system>`` elements added, written to a private temporary folder (never the working
directory) that is deleted as soon as JSBSim has read it. The model's other files are
symlinked, not copied.
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

from pncag_fdm.core.errors import ProfileError
from pncag_fdm.fdm.profile import AirframeProfile, find_aircraft_file

__all__ = ["AUTOPILOT_SYSTEM", "jsbsim_module", "load_model", "model_file", "wrapper_xml"]

#: the autopilot system's file name (``aircraft/pncag_autopilot.xml``), without its suffix
AUTOPILOT_SYSTEM = "pncag_autopilot"


def jsbsim_module():
    """Import jsbsim silenced (JSBSIM_DEBUG=0 before the first FGFDMExec, logger at FATAL)."""
    os.environ["JSBSIM_DEBUG"] = "0"
    import jsbsim

    jsbsim.set_logger(jsbsim.DefaultLogger(jsbsim.LogLevel.FATAL))
    return jsbsim


def model_file(model: str, jsbsim_root: Path) -> Path | None:
    """The aircraft XML of JSBSim model ``model``, or None when there is none.

    The project's own models come first: ``<folder>/<model>/<model>.xml`` in the aircraft folders
    searched for profiles (:func:`pncag_fdm.fdm.profile.default_search_dirs`), with their engine and
    propeller files in ``<model>/Engines/`` (where JSBSim looks first); then the jsbsim wheel's
    ``aircraft/<model>/<model>.xml``.
    """
    try:
        return find_aircraft_file(f"{model}/{model}.xml")
    except ProfileError:
        pass
    wheel = jsbsim_root / "aircraft" / model / f"{model}.xml"
    return wheel if wheel.is_file() else None


def wrapper_xml(model_xml: Path, engines: int) -> bytes:
    """The model XML without outputs, with the pncag systems added."""
    tree = ET.parse(model_xml)
    root = tree.getroot()
    for out in root.findall("output"):
        root.remove(out)
    fcs = root.find("flight_control")
    index = list(root).index(fcs) if fcs is not None else len(root)
    ap = ET.Element("system", {"file": AUTOPILOT_SYSTEM})
    fan = ET.Element("system", {"name": "pncag throttle fan-out"})
    channel = ET.SubElement(fan, "channel", {"name": "pncag throttle", "execute": "pncag/engaged"})
    gain = ET.SubElement(channel, "pure_gain", {"name": "pncag/speed/throttle-out"})
    ET.SubElement(gain, "input").text = "pncag/speed/throttle"
    ET.SubElement(gain, "gain").text = "1"
    for i in range(engines):
        ET.SubElement(gain, "output").text = f"fcs/throttle-cmd-norm[{i}]"
    root.insert(index, fan)
    root.insert(index, ap)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def load_model(profile: AirframeProfile, dt_s: float):
    """A new ``FGFDMExec`` with ``profile``'s model and the pncag systems loaded (the module docstring), at ``dt_s``."""
    jsbsim = jsbsim_module()
    root = Path(jsbsim.get_default_root_dir())
    model = profile.jsbsim_model
    model_xml = model_file(model, root)
    if model_xml is None:
        raise ProfileError(
            f"{profile.source_file}: key 'airframe.jsbsim_model': expected a model of the jsbsim wheel or "
            f"a {model}/{model}.xml in the aircraft folders, found neither ({root / 'aircraft' / model})"
        )
    src_dir = model_xml.parent
    ap_file = find_aircraft_file(f"{AUTOPILOT_SYSTEM}.xml")
    fdm = jsbsim.FGFDMExec(str(root))
    fdm.set_debug_level(0)
    fdm.set_dt(dt_s)  # before the load: JSBSim's components take their step from the executive when built
    with tempfile.TemporaryDirectory(prefix="pncag_jsbsim_") as tmp:
        dst = Path(tmp) / model
        dst.mkdir()
        for entry in src_dir.iterdir():
            if entry.name != model_xml.name:
                (dst / entry.name).symlink_to(entry)
        (dst / model_xml.name).write_bytes(wrapper_xml(model_xml, profile.throttle.engines))
        fdm.set_aircraft_path(tmp)
        fdm.set_engine_path(str(root / "engine"))
        fdm.set_systems_path(str(ap_file.parent))
        try:
            ok = fdm.load_model(model)
        except Exception as exc:  # jsbsim raises BaseError/RuntimeError subclasses
            raise ProfileError(f"{profile.source_file}: JSBSim could not load model {model!r}: {exc}") from None
        if not ok:
            raise ProfileError(f"{profile.source_file}: JSBSim could not load model {model!r}")
    fdm.disable_output()
    fdm.set_dt(dt_s)
    n_eng = fdm.get_propulsion().get_num_engines()
    if n_eng != profile.throttle.engines:
        raise ProfileError(
            f"{profile.source_file}: key 'throttle.engines': expected {n_eng} (the engines of {model}), "
            f"got {profile.throttle.engines}"
        )
    return fdm
