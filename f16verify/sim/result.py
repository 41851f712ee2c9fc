"""The result of one simulation: named signals (SI units, radians) and how the run ended."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

COMPLETED, STOPPED = "completed", "stopped"


@dataclass
class SimulationResult:
    """Every recorded signal as a named numpy array (``result["alpha2.rm"]``).

    ``status`` is ``"completed"`` or ``"stopped"``; a stopped run (envelope, divergence,
    NaN) holds the samples up to the stop and the one-line ``reason``.
    """

    signals: dict[str, np.ndarray]
    status: str = COMPLETED
    reason: str = ""
    stop_time: float | None = None
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"no signal {name!r}; available: {', '.join(self.signals)}") from None

    def __contains__(self, name: str) -> bool:
        return name in self.signals

    @property
    def t(self) -> np.ndarray:
        return self.signals["t"]

    @property
    def completed(self) -> bool:
        return self.status == COMPLETED

    @property
    def columns(self) -> list[str]:
        return list(self.signals)

    def to_csv(self, path: str | Path, stride: int = 1) -> Path:
        """Write the signals as CSV columns with the same names (SI, rad; 17 significant digits: exact round trip).

        ``stride`` > 1 writes every stride-th sample (the last one always included).
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        cols = self.columns
        data = np.column_stack([self.signals[c] for c in cols]) if cols else np.empty((0, 0))
        if stride > 1 and data.shape[0]:
            keep = np.unique(np.r_[np.arange(0, data.shape[0], stride), data.shape[0] - 1])
            data = data[keep]
        with path.open("w", newline="") as fh:
            fh.write(",".join(cols) + "\n")
            np.savetxt(fh, data, fmt="%.17g", delimiter=",")
        return path
