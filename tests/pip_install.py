"""`pip install .` into a fresh virtual environment, then the README's first
Python script, run as written from an empty directory.

The venv sees the system site-packages so that numpy, pyvista and matplotlib
(installed by scripts/setup.sh) are not downloaded again on every run; mpe
itself must come from the venv, never from the source tree or build/python.
Usage: pip_install.py SOURCE_DIR WORK_DIR
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

source, work = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}


def sh(*cmd, cwd=None):
    print("+", " ".join(map(str, cmd)), flush=True)
    subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, check=True)


venv = work / "venv"
sh(sys.executable, "-m", "venv", "--system-site-packages", venv)
python = venv / "bin" / "python"
sh(python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", source)

readme = (source / "README.md").read_text()
m = re.search(r"<!-- readme-example:.*?-->\s*```python\n(.*?)```", readme, re.S)
if not m:
    sys.exit("README.md: no python block after a '<!-- readme-example' marker")
run_dir = work / "user"
run_dir.mkdir()
(run_dir / "example.py").write_text(
    "import mpe, sys\n"
    f"assert mpe.__file__.startswith({str(venv)!r}), 'mpe imported from ' + mpe.__file__\n"
    + m.group(1))
sh(python, "example.py", cwd=run_dir)

out = run_dir / "out" / "gaussian"
for f in ("particles.pvd", "gauges.csv", "run.json", "gauges.png", "snapshot.png"):
    if not (out / f).is_file() or (out / f).stat().st_size == 0:
        sys.exit(f"the README example did not write {out / f}")
print("pip install . and the README example: ok")
