"""Library files: where a library PATH's files are, reading them with one-line errors,
and writing them compactly.

A library PATH names one file per mode: ``<stem>_esec.json`` and ``<stem>_sec.json``
(``esec-library/1`` template libraries) and ``<stem>_hmm.json`` (the HMM baseline's
``esec-hmm/1`` models, ``hmm_core``), where the stem is PATH without ``.json`` (and
without a trailing ``_esec`` / ``_sec`` / ``_hmm``); a directory PATH stands for
``PATH/block_world.json``. The default is the committed block-world library, package
data (``libraries/block_world_esec.json``, ``_sec.json`` and ``_hmm.json``).
"""
from __future__ import annotations

import json
import os

from esec_drake.event_chain.port_types import Esec
from esec_drake.output_files import write_text
from esec_drake.prediction.hmm_core import MODE as HMM
from esec_drake.prediction.hmm_core import HmmLibrary, save_hmm_library
from esec_drake.prediction.predictor_core import MODES, Prediction, TemplateLibrary, predict
from esec_drake.resources import library_folder

DEFAULT_LIBRARY = os.path.join(library_folder(), "block_world.json")
# the libraries of the 35 actions of the paper's Figure 5 (esec study --actions all)
FIGURE5_LIBRARY = os.path.join(library_folder(), "figure5.json")
# Every mode a library PATH has a file for: the template libraries' and the HMM baseline's
ALL_MODES = MODES + (HMM,)


class LibraryError(Exception):
    """A missing or bad library file: one line naming the file and the field."""


def library_paths(path: str, modes=MODES) -> dict[str, str]:
    """The library files a library PATH names for ``modes`` (default the template
    libraries' two), {mode: file}."""
    path = os.fspath(path)
    if os.path.isdir(path) or path.endswith(("/", os.sep)):
        path = os.path.join(path, os.path.basename(DEFAULT_LIBRARY))
    stem = path[:-5] if path.endswith(".json") else path
    for suffix in tuple(f"_{m}" for m in ALL_MODES):
        if stem.endswith(suffix):
            stem = stem[: -len(suffix)]
            break
    return {mode: f"{stem}_{mode}.json" for mode in modes}


def load_library(path: str | None, mode: str) -> TemplateLibrary | HmmLibrary:
    """The ``mode`` library of library PATH (None or "": the default library)."""
    path = path or DEFAULT_LIBRARY
    file = library_paths(path, ALL_MODES)[mode]
    if not os.path.isfile(file):
        extra = f" --modes {mode}" if mode == HMM else ""
        raise LibraryError(f"{file}: no such library file (build it with esec study "
                           f"--build-library{extra} --library {path})")
    try:
        library = HmmLibrary.load(file) if mode == HMM else TemplateLibrary.load(file)
    except ValueError as e:
        raise LibraryError(str(e).splitlines()[0]) from None
    if library.mode != mode:
        raise LibraryError(f"{file}: field 'mode': expected {mode!r}, got {library.mode!r}")
    return library


def predict_chain(library: TemplateLibrary | HmmLibrary, esec: Esec) -> Prediction:
    """The causal prediction of a complete chain in the library's mode: ESEC on the chain,
    SEC on its T/N-changing columns (``Esec.sec()``), the HMM on its per-frame states."""
    if isinstance(library, HmmLibrary):
        return library.predict(esec)
    return predict(library, esec.sec() if library.mode == "sec" else esec)


def library_text(data: dict) -> str:
    """An esec-library/1 document as JSON text with one template chain per line (a
    quarter of the size of indented JSON; ``TemplateLibrary.load`` reads either)."""
    compact = lambda v: json.dumps(v, separators=(",", ":"))
    lines = ["{"]
    lines += [f" {json.dumps(k)}: {json.dumps(v)}," for k, v in data.items() if k != "templates"]
    lines.append(' "templates": {')
    classes = list(data["templates"].items())
    for c, (name, chains) in enumerate(classes):
        lines.append(f"  {json.dumps(name)}: [")
        lines += [f"   {compact(e)}{',' if i < len(chains) - 1 else ''}"
                  for i, e in enumerate(chains)]
        lines.append(f"  ]{',' if c < len(classes) - 1 else ''}")
    lines += [" }", "}"]
    return "\n".join(lines) + "\n"


def save_library(library: TemplateLibrary | HmmLibrary, file: str) -> None:
    if isinstance(library, HmmLibrary):
        save_hmm_library(library, file)
    else:
        write_text(file, library_text(library.to_json()))
