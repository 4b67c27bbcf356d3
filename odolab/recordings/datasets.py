"""Named real-robot datasets from the OptiOdom project (MIT licence), shipped inside the package.

``fetch("diff/square/230620202042")`` returns the dataset's folder, every file
checked against its SHA-256 in ``registry.txt`` (pinned to one OptiOdom commit).
It looks, in order:

1. in the folder that the environment variable ``ODOLAB_DATA`` names (a local copy
   of OptiOdom's ``data/`` folder: an override, e.g. for a teacher's own recordings
   in the same layout);
2. in the package itself: the recordings the course uses ship gzipped in
   ``odolab/recordings/data/`` with OptiOdom's licence beside them, and are
   unpacked once into a cache folder — so a clone or an installed wheel works
   offline;
3. on the network: :mod:`pooch` downloads any other registered file once, verifies
   and caches it.

Credit: R. B. Sousa, M. R. Petry, A. P. Moreira, P. Costa, *OptiOdom*,
github.com/sousarbarb/optiodom, MIT licence (``odolab/recordings/data/LICENSE``).
"""
from __future__ import annotations

import gzip
import hashlib
import os
from importlib import resources
from pathlib import Path

COMMIT = "8e025fd7a30c7152132e0ae53ba23bbc909f5a81"
"""The OptiOdom commit every file is pinned to."""
BASE_URL = f"https://raw.githubusercontent.com/sousarbarb/optiodom/{COMMIT}/data/"


def registry():
    """{relative path: SHA-256} of every file the kit knows."""
    text = resources.files("odolab.recordings").joinpath("registry.txt").read_text()
    return dict(line.split() for line in text.splitlines() if line.strip())


def names():
    """The dataset names: ``<robot>/<path>/<id>``."""
    return sorted({str(Path(p).parent) for p in registry()})


def _files(name):
    files = {p: h for p, h in registry().items() if str(Path(p).parent) == name}
    if not files:
        raise ValueError(f"unknown dataset {name!r}; known: {', '.join(names())}")
    return files


def _sha256(data):
    return hashlib.sha256(data).hexdigest()


def _verified(rel, data, where):
    if _sha256(data) != registry()[rel]:
        raise ValueError(f"{where}: SHA-256 differs from the pinned OptiOdom file {rel}")
    return data


def packaged(name):
    """Whether every file of dataset ``name`` ships inside the package."""
    shipped = resources.files("odolab.recordings").joinpath("data")
    return all(shipped.joinpath(rel + ".gz").is_file() for rel in _files(name))


def cache_folder():
    """Where downloaded and unpacked recordings are kept (pooch's cache folder for odolab)."""
    import pooch
    return Path(pooch.os_cache("odolab"))


def _unpack(name, files):
    """The shipped files of ``name``, unpacked (once) and verified, in the cache folder."""
    shipped = resources.files("odolab.recordings").joinpath("data")
    root = cache_folder() / "packaged" / COMMIT
    for rel in files:
        target = root / rel
        if target.is_file() and _sha256(target.read_bytes()) == files[rel]:
            continue
        data = _verified(rel, gzip.decompress(shipped.joinpath(rel + ".gz").read_bytes()), f"packaged {rel}.gz")
        target.parent.mkdir(parents=True, exist_ok=True)
        temporary = target.with_suffix(f"{target.suffix}.{os.getpid()}.part")    # one per process
        temporary.write_bytes(data)
        temporary.replace(target)                 # whole files only, even if two kernels unpack at once
    return root / name


def fetch(name):
    """The local folder of dataset ``name`` (see :func:`names`), verified file by file."""
    files = _files(name)
    local = os.environ.get("ODOLAB_DATA")
    if local:
        for rel in files:
            path = Path(local) / rel
            if not path.is_file():
                raise ValueError(f"{path}: missing from ODOLAB_DATA={local}")
            _verified(rel, path.read_bytes(), path)
        return Path(local) / name
    if packaged(name):
        return _unpack(name, files)
    import pooch
    store = pooch.create(path=cache_folder(), base_url=BASE_URL, registry=registry())
    paths = [store.fetch(rel) for rel in files]
    return Path(paths[0]).parent
