#!/usr/bin/env bash
# Creates .venv-reference/ at the repository root with the reference tools the tests use.
# Idempotent: an existing venv is reused and only missing packages are installed.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
venv="$root/.venv-reference"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "$root/tests/reference/requirements.txt"
"$venv/bin/python" -c "import bvh, numpy, scipy, OneEuroFilter, hmmlearn, prometheus_client; print('reference venv ready:', '$venv')"
