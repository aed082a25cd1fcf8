"""The logger of :func:`rlcontrol.gym.learn`, in stable-baselines3's vocabulary: ``configure(folder,
format_strings)`` gives a :class:`Logger` whose ``record(key, value)`` and ``dump(step)`` write one
row per episode to every output:

- ``"csv"``: ``<folder>/progress.csv`` (SB3's file name), one row per ``dump``, a header of the
  keys (rewritten with the new columns when a key appears later, as SB3 does);
- ``"tensorboard"``: event files in ``<folder>`` through ``torch.utils.tensorboard`` or, failing
  that, ``tensorboardX``; with neither installed this output is skipped silently (nothing is
  installed for it, and nothing is required);
- ``"stdout"``: the values of every dump printed as ``key: value`` lines.

The rows :func:`rlcontrol.gym.learn` records after every episode: ``time/episodes``,
``time/total_timesteps``, ``time/time_elapsed`` (seconds), ``rollout/ep_rew`` (the episode's
return, the sum of its rewards), ``rollout/ep_len``, ``rollout/ep_rew_mean`` and
``rollout/ep_len_mean`` (over the last 100 episodes, SB3's window) and ``rollout/terminated``
(1 when the episode ended in a terminal state); the step of TensorBoard's scalars is
``time/total_timesteps``.
"""

from __future__ import annotations

import csv
import datetime
import os
import tempfile
from typing import Any, Dict, List, Optional, Sequence

from .._rlcontrol import InvalidInputError

__all__ = ["Logger", "configure", "FORMATS"]

#: The output formats ``configure`` knows.
FORMATS = ("stdout", "csv", "tensorboard")


def _summary_writer(folder: str) -> Any:
    """TensorBoard's ``SummaryWriter`` on ``folder``, or None when neither PyTorch's nor
    tensorboardX's is importable."""
    try:
        from torch.utils.tensorboard import SummaryWriter
    except ImportError:
        try:
            from tensorboardX import SummaryWriter
        except ImportError:
            return None
    return SummaryWriter(log_dir=folder)


class _CsvOutput:
    """``progress.csv``: one row per dump; a key seen for the first time adds a column (the
    file is rewritten with the longer header, earlier rows empty there)."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.keys: List[str] = []
        self.file = open(path, "w", newline="", encoding="utf-8")
        self.rows = 0

    def write(self, values: Dict[str, Any], step: int) -> None:
        new = [k for k in values if k not in self.keys]
        if new:
            self.keys.extend(new)
            if self.rows:
                self.file.close()
                with open(self.path, newline="", encoding="utf-8") as f:
                    old = list(csv.DictReader(f))
                self.file = open(self.path, "w", newline="", encoding="utf-8")
                writer = csv.DictWriter(self.file, fieldnames=self.keys)
                writer.writeheader()
                writer.writerows(old)
            else:
                csv.DictWriter(self.file, fieldnames=self.keys).writeheader()
        csv.DictWriter(self.file, fieldnames=self.keys).writerow({k: values.get(k, "") for k in self.keys})
        self.file.flush()
        self.rows += 1

    def close(self) -> None:
        self.file.close()


class _TensorBoardOutput:
    def __init__(self, writer: Any) -> None:
        self.writer = writer

    def write(self, values: Dict[str, Any], step: int) -> None:
        for key, value in values.items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                self.writer.add_scalar(key, value, step)
        self.writer.flush()

    def close(self) -> None:
        self.writer.close()


class _StdoutOutput:
    def write(self, values: Dict[str, Any], step: int) -> None:
        print("  ".join(f"{key}: {value}" for key, value in values.items()), flush=True)

    def close(self) -> None:
        pass


class Logger:
    """Key-value rows written to its outputs (SB3's ``Logger``): ``record`` a value under a key,
    ``dump`` the recorded row (then cleared) at a step, ``close`` the files. ``dir`` is its
    folder; ``output_formats`` the outputs kept (``tensorboard`` is absent when no writer is
    installed)."""

    def __init__(self, folder: str, output_formats: Sequence[str]) -> None:
        self.dir = folder
        self.name_to_value: Dict[str, Any] = {}
        self.outputs: List[Any] = []
        self.output_formats: List[str] = []
        for name in output_formats:
            if name not in FORMATS:
                raise InvalidInputError(f"unknown log format {name!r}; expected one of {', '.join(FORMATS)}")
            if name == "csv":
                os.makedirs(folder, exist_ok=True)
                self.outputs.append(_CsvOutput(os.path.join(folder, "progress.csv")))
            elif name == "tensorboard":
                writer = _summary_writer(folder)
                if writer is None:
                    continue
                self.outputs.append(_TensorBoardOutput(writer))
            else:
                self.outputs.append(_StdoutOutput())
            self.output_formats.append(name)

    def record(self, key: str, value: Any) -> None:
        """Records ``value`` under ``key`` for the next ``dump``."""
        self.name_to_value[key] = value

    def dump(self, step: int = 0) -> None:
        """Writes the recorded row to every output at ``step``, then clears it."""
        if self.name_to_value:
            for output in self.outputs:
                output.write(self.name_to_value, step)
        self.name_to_value = {}

    def close(self) -> None:
        """Closes the outputs."""
        for output in self.outputs:
            output.close()


def configure(folder: Optional[str] = None, format_strings: Optional[Sequence[str]] = None) -> Logger:
    """A :class:`Logger` writing to ``folder`` (default: a new ``rlcontrol-<date>`` folder in the
    temporary directory) in the formats ``format_strings`` (default ``["csv"]``; ``"stdout"``,
    ``"csv"``, ``"tensorboard"``), as SB3's ``stable_baselines3.common.logger.configure``."""
    if folder is None:
        stamp = datetime.datetime.now().strftime("rlcontrol-%Y-%m-%d-%H-%M-%S-%f")
        folder = os.path.join(tempfile.gettempdir(), stamp)
    if isinstance(format_strings, str):
        raise InvalidInputError("format_strings is a list of formats, e.g. ['csv', 'tensorboard']")
    formats = ["csv"] if format_strings is None else list(format_strings)
    return Logger(os.fspath(folder), formats)
