"""Named real-robot datasets from the OptiOdom project (MIT licence), fetched on first use.

``fetch("diff/square/230620202042")`` returns the dataset's folder.  With the
environment variable ``ODOLAB_DATA`` set to a local copy of OptiOdom's
``data/`` folder (as the tests and CI do), it works offline and checks every
file against its SHA-256; otherwise :mod:`pooch` downloads the files once,
pinned to one commit of the repository, verifies them and caches them.

Credit: R. B. Sousa, M. R. Petry, A. P. Moreira, P. Costa, *OptiOdom*,
github.com/sousarbarb/optiodom, MIT licence.
"""
from __future__ import annotations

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


def _sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def fetch(name):
    """The local folder of dataset ``name`` (see :func:`names`), verified file by file."""
    files = _files(name)
    local = os.environ.get("ODOLAB_DATA")
    if local:
        for rel, digest in files.items():
            path = Path(local) / rel
            if not path.is_file():
                raise ValueError(f"{path}: missing from ODOLAB_DATA={local}")
            if _sha256(path) != digest:
                raise ValueError(f"{path}: SHA-256 differs from the pinned OptiOdom file")
        return Path(local) / name
    import pooch
    store = pooch.create(path=pooch.os_cache("odolab"), base_url=BASE_URL, registry=registry())
    paths = [store.fetch(rel) for rel in files]
    return Path(paths[0]).parent
