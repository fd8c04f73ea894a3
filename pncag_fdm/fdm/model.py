"""Loading a JSBSim model with the pncag systems: the only place that makes an ``FGFDMExec``.

The model is one of the jsbsim wheel or one of the project's own (``aircraft/<model>/<model>.xml``
with its ``Engines/`` folder, found first; see :func:`model_file`). Neither XML carries our
system, and JSBSim cannot add one to a loaded model, so :func:`load_model` loads a wrapper: the
model's ``<model>.xml`` with its ``<output>`` elements removed (no files are ever written) and
the autopilot's ``<system>`` added, written to a private temporary folder (never the working
directory) that is deleted as soon as JSBSim has read it, beside the copy of the autopilot that
:func:`autopilot_xml` makes for the profile. The model's other files are symlinked, not copied.
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

from pncag_fdm.core.errors import ProfileError
from pncag_fdm.fdm.profile import AirframeProfile, find_aircraft_file

__all__ = [
    "AUTOPILOT_SYSTEM",
    "autopilot_components",
    "autopilot_execrate",
    "autopilot_xml",
    "jsbsim_module",
    "load_model",
    "model_file",
    "wrapper_xml",
]

#: the autopilot system's file name (``aircraft/pncag_autopilot.xml``), without its suffix
AUTOPILOT_SYSTEM = "pncag_autopilot"
#: the property that switches the autopilot's loops on: the channels it gates run at the loops' rate
ENGAGED = "pncag/engaged"
#: the component whose output is the throttle command of every engine
THROTTLE = "pncag/speed/throttle"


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


def wrapper_xml(model_xml: Path) -> bytes:
    """The model XML without outputs, with the autopilot's system added before the flight control."""
    tree = ET.parse(model_xml)
    root = tree.getroot()
    for out in root.findall("output"):
        root.remove(out)
    fcs = root.find("flight_control")
    index = list(root).index(fcs) if fcs is not None else len(root)
    root.insert(index, ET.Element("system", {"file": AUTOPILOT_SYSTEM}))
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def autopilot_execrate(rate_hz: float | None, dt_s: float) -> int:
    """Frames per run of the loops: the whole number nearest ``1 / (rate_hz dt_s)``, at least 1 (every frame
    when ``rate_hz`` is None)."""
    if rate_hz is None:
        return 1
    return max(1, round(1.0 / (rate_hz * dt_s)))


def autopilot_xml(autopilot_file: Path, execrate: int, engines: int) -> bytes:
    """The autopilot system as JSBSim reads it: its engaged channels every ``execrate``-th frame, and the
    throttle component's output on each of ``engines`` engines."""
    tree = ET.parse(autopilot_file)
    root = tree.getroot()
    throttle = None
    for channel in root.iter("channel"):
        if channel.get("execute") == ENGAGED and execrate > 1:
            channel.set("execrate", str(execrate))
        for comp in channel:
            if comp.get("name") == THROTTLE:
                throttle = comp
    if throttle is None:
        raise ProfileError(f"{autopilot_file}: no component named {THROTTLE!r} (the throttle command)")
    for i in range(engines):
        ET.SubElement(throttle, "output").text = f"fcs/throttle-cmd-norm[{i}]"
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def autopilot_components(autopilot_file: Path) -> tuple[str, ...]:
    """The properties of the components of the autopilot's engaged channels, in their order."""
    root = ET.parse(autopilot_file).getroot()
    return tuple(
        comp.get("name")
        for channel in root.iter("channel")
        if channel.get("execute") == ENGAGED
        for comp in channel
        if comp.get("name")  # a component: every child of a channel is one, named by its output property
    )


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
    execrate = autopilot_execrate(profile.autopilot_rate_hz, dt_s)
    fdm = jsbsim.FGFDMExec(str(root))
    fdm.set_debug_level(0)
    fdm.set_dt(dt_s)  # before the load: JSBSim's components take their step from the executive when built
    with tempfile.TemporaryDirectory(prefix="pncag_jsbsim_") as tmp:
        dst = Path(tmp) / model
        dst.mkdir()
        for entry in src_dir.iterdir():
            if entry.name != model_xml.name:
                (dst / entry.name).symlink_to(entry)
        (dst / model_xml.name).write_bytes(wrapper_xml(model_xml))
        (Path(tmp) / ap_file.name).write_bytes(autopilot_xml(ap_file, execrate, profile.throttle.engines))
        fdm.set_aircraft_path(tmp)
        fdm.set_engine_path(str(root / "engine"))
        fdm.set_systems_path(tmp)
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
