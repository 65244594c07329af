"""The paper's behaviour analysis, in-process: labels, behaviours, strategies, lazy pursuers."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from pursuit import _native


@dataclass
class Analysis:
    """What ``pursuit analyze`` writes, read back: the output folder, the headline numbers
    (``analysis.json``), every table (``labels``, ``actions``, ``behaviours``,
    ``strategies``, ``clusters``, ``lazy``, ...) as a DataFrame by file name, and the seconds
    the analysis took."""

    out: Path
    headline: dict
    tables: dict
    seconds: float

    def __getitem__(self, table: str) -> pd.DataFrame:
        return self.tables[table]


def analyze(
    folder: str | os.PathLike,
    out: str | os.PathLike | None = None,
    config: str | os.PathLike | None = None,
    overwrite: bool = False,
    **settings: Any,
) -> Analysis:
    """Analyses the folder of games ``folder`` as ``pursuit analyze FOLDER`` does.

    ``out`` defaults to ``FOLDER/analysis``; ``config`` is a scenario file whose
    ``[analysis]`` table sets the analysis, and ``settings`` override its fields (``k=4``,
    ``features="histogram"``); refusals are ``ValueError`` with the command line's text.
    """
    out = Path(folder) / "analysis" if out is None else Path(out)
    headline, seconds = _native.analyze(
        os.fspath(folder), os.fspath(out), None if config is None else os.fspath(config), settings, overwrite
    )
    tables = {p.stem: pd.read_csv(p) for p in sorted(out.glob("*.csv"))}
    return Analysis(out=out, headline=json.loads(headline), tables=tables, seconds=seconds)
