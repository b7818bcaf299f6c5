"""MJCF assets of the simulated robots and scenes (installed as ``sim.models``)."""

from importlib import resources
from pathlib import Path


def model_path(name: str) -> Path:
    """Return the filesystem path of the MJCF file ``name`` shipped with the package.

    Parameters
    ----------
    name : str
        File name inside ``models/``, e.g. ``"lwr4.xml"``.

    Returns
    -------
    pathlib.Path
        Absolute path to the file (works from an editable checkout and an installed wheel).
    """
    path = Path(str(resources.files(__name__).joinpath(name)))
    if not path.is_file():
        available = sorted(p.name for p in path.parent.glob("*.xml"))
        raise ValueError(f"name: no model file {name!r}; available: {available}")
    return path
