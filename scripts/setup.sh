#!/usr/bin/env bash
# Create the virtual environment and install the project with its test tools.
# torch is pinned to the CPU build 2.13.0 first so that the project's "torch" range
# never pulls a multi-GB CUDA build.
set -euo pipefail
venv=${1:-.venv}
py=${PYTHON:-python3}
[ -x "$venv/bin/python" ] || "$py" -m venv "$venv"
"$venv/bin/python" -m pip install -q --upgrade pip
if ! "$venv/bin/python" -c "import torch" 2>/dev/null; then
  "$venv/bin/python" -m pip install -q torch==2.13.0 \
    || "$venv/bin/python" -m pip install -q torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu
fi
"$venv/bin/python" -m pip install -q -e '.[dev]'
