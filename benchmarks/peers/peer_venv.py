"""The virtual environment of the peer benchmarks: ``benchmarks/peers/.venv``, or the one
``RLCONTROL_PEERS_VENV`` names. ``enter`` re-runs the calling script inside it, creating it and
installing what is missing first.

mushroom-rl imports PyTorch, which PyPI serves with its CUDA libraries (several GB). Only the
CPU build is installed: the wheel from PyTorch's CPU index, or, where that index cannot be
reached, Debian's ``python3-torch`` (CPU only; installed with apt-get when running as root)
linked into the environment. mushroom-rl itself is then installed without its pinned
dependencies (its ``torch==2.5.1`` would pull the CUDA wheels), with the others named here."""

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

VENV = Path(os.environ.get("RLCONTROL_PEERS_VENV", Path(__file__).resolve().parent / ".venv"))
TORCH_CPU_INDEX = "https://download.pytorch.org/whl/cpu"
DEBIAN_TORCH = Path("/usr/lib/python3/dist-packages/torch")
# mushroom-rl's requirements but torch (and its exact pins).
MUSHROOM_DEPENDENCIES = ["numpy<2", "scipy", "scikit-learn", "matplotlib", "joblib", "tqdm", "pygame",
                         "opencv-python>=4.7"]


def python() -> Path:
    """The environment's interpreter."""
    return VENV / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def pip(interpreter: Path, *arguments: str, check: bool = True) -> bool:
    """Runs ``pip install`` with ``arguments`` in the environment; whether it succeeded."""
    run = subprocess.run([str(interpreter), "-m", "pip", "install", "--quiet", *arguments])
    if check and run.returncode:
        raise SystemExit(f"pip install {' '.join(arguments)} failed")
    return run.returncode == 0


def imports(interpreter: Path, modules: str) -> bool:
    return subprocess.run([str(interpreter), "-c", f"import {modules}"], capture_output=True).returncode == 0


def cpu_torch(interpreter: Path) -> None:
    """Makes ``import torch`` work in the environment with a CPU-only PyTorch."""
    if imports(interpreter, "torch"):
        return
    print(f"installing PyTorch (CPU) from {TORCH_CPU_INDEX}", file=sys.stderr)
    if pip(interpreter, "--retries", "0", "--timeout", "20", "torch", "--index-url", TORCH_CPU_INDEX,
           check=False):
        return
    if not DEBIAN_TORCH.exists() and shutil.which("apt-get") and os.geteuid() == 0:
        print("the CPU index is out of reach: installing Debian's python3-torch", file=sys.stderr)
        subprocess.run(["apt-get", "install", "-y", "-qq", "python3-torch"], check=False,
                       env={**os.environ, "DEBIAN_FRONTEND": "noninteractive"})
    if not DEBIAN_TORCH.exists():
        raise SystemExit("no CPU-only PyTorch: install one into the environment "
                         f"({interpreter} -m pip install torch --index-url {TORCH_CPU_INDEX})")
    # Only the torch package is put on the environment's path, not the rest of Debian's.
    linked = VENV / "debian-torch"
    linked.mkdir(exist_ok=True)
    if not (linked / "torch").exists():
        (linked / "torch").symlink_to(DEBIAN_TORCH)
    purelib = subprocess.run([str(interpreter), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    Path(purelib, "debian_torch.pth").write_text(f"{linked.resolve()}\n")
    pip(interpreter, "typing_extensions", "sympy")
    if not imports(interpreter, "torch"):
        raise SystemExit("Debian's python3-torch does not import in the environment")


def install(interpreter: Path, packages: list) -> None:
    """Installs ``packages``; mushroom-rl on a CPU-only PyTorch, without its pins."""
    others = [p for p in packages if p != "mushroom-rl"]
    if len(others) < len(packages):
        cpu_torch(interpreter)
        pip(interpreter, *MUSHROOM_DEPENDENCIES, *others)
        pip(interpreter, "--no-deps", "mushroom-rl")
    else:
        pip(interpreter, *others)


def enter(script: str, packages: list, modules: str) -> None:
    """Re-runs ``script`` (with this process's arguments) in the environment unless already
    there; creates it if needed and installs ``packages`` when importing ``modules``
    (comma-separated) fails in it."""
    if Path(sys.prefix).resolve() == VENV.resolve():
        return
    interpreter = python()
    if not interpreter.exists():
        print(f"creating {VENV}", file=sys.stderr)
        venv.create(VENV, with_pip=True)
    if not imports(interpreter, modules):
        print(f"installing {', '.join(packages)} into {VENV}", file=sys.stderr)
        install(interpreter, packages)
    os.execv(str(interpreter), [str(interpreter), script, *sys.argv[1:]])
