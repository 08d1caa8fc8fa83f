#!/usr/bin/env bash
# Install leacl (and, with --dev, its test tools) into the active Python, without prompts.
#
# Why a script and not a bare `pip install -e .`: with no torch present, pip resolves `torch`
# to a multi-GB CUDA build even on machines without a GPU. On a CPU-only machine we therefore
# install the CPU build first (LEACL_TORCH, default torch==2.13.0); a GPU user either has a CUDA
# torch installed already (it is kept) or sets LEACL_TORCH to the build they want.
set -euo pipefail

PYTHON="${PYTHON:-python3}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="$here"
if [[ "${1:-}" == "--dev" ]]; then
    target="$here[dev]"
fi

if ! "$PYTHON" -c "import torch" >/dev/null 2>&1; then
    if command -v nvidia-smi >/dev/null 2>&1 && nvidia-smi -L >/dev/null 2>&1; then
        torch_spec="${LEACL_TORCH:-torch>=2.3}"
        echo "leacl install: NVIDIA GPU found, installing $torch_spec (CUDA build)"
        "$PYTHON" -m pip install --quiet "$torch_spec"
    else
        torch_spec="${LEACL_TORCH:-torch==2.13.0}"
        echo "leacl install: no NVIDIA GPU, installing the CPU build of $torch_spec"
        # A CPU wheel already on this machine (pip's find-links) first, its dependencies from the
        # usual index; else PyTorch's CPU-only index, since PyPI's default Linux wheel pulls
        # ~3 GB of CUDA libraries.
        if "$PYTHON" -m pip install --quiet --no-index --no-deps "$torch_spec" 2>/dev/null; then
            "$PYTHON" -m pip install --quiet "$torch_spec"
        else
            "$PYTHON" -m pip install --quiet "$torch_spec" \
                --index-url "${LEACL_TORCH_INDEX:-https://download.pytorch.org/whl/cpu}"
        fi
    fi
fi

"$PYTHON" -m pip install --quiet -e "$target"
# Write LIBERO's path configuration once so that nothing ever asks for it on stdin.
"$PYTHON" -m leacl doctor --quiet
