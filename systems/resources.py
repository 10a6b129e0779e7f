"""Where the package's own data lives: models, scenes, template libraries and the
paper's reference data. All of it is package data (read with ``importlib.resources``), so
the commands run from any directory, from a checkout or from an installed wheel.
"""
from __future__ import annotations

import os
from importlib.resources import files

# The Drake package (models/package.xml) that scenario files name their models in, as
# package://esec_models/...
MODELS_PACKAGE = "esec_models"


def _folder(package: str) -> str:
    # An installed package or a checkout is a folder on disk: Drake's parsers need paths.
    return os.fspath(files(package))


def models_folder() -> str:
    """The folder of models/package.xml (Drake package ``esec_models``)."""
    return _folder("esec_drake.models")


def scene_file(name: str) -> str:
    """A shipped scenario file: ``scenes/<name>`` or a sequence file of sequences/."""
    return os.path.join(_folder("esec_drake.cli"), name)


def library_folder() -> str:
    """The folder of the committed template libraries."""
    return _folder("esec_drake.libraries")


def reference_file(name: str) -> str:
    """One of the paper's reference JSON files (Figure 1, Tables 1-2, iiwa14 kinematics)."""
    return os.path.join(_folder("esec_drake.reference"), name)


def resolve_model_url(parser, url: str) -> str:
    """A model-directives or model file named in a scenario, as a path: ``package://`` URLs
    through the parser's package map (which knows ``esec_models``), other strings as
    paths."""
    if url.startswith("package://"):
        return parser.package_map().ResolveUrl(url)
    return url


def sequence_file(name: str) -> str:
    """A sequence file given on the command line: a path, or the name of a shipped one
    (``sequence1`` or ``sequence1.yaml`` for the package's sequences/sequence1.yaml)."""
    if os.path.isfile(name):
        return name
    for candidate in (name, name + ".yaml"):
        shipped = scene_file(os.path.basename(candidate))
        if os.path.basename(candidate) == candidate and os.path.isfile(shipped):
            return shipped
    return name  # reported as missing by the reader, under the user's own name
