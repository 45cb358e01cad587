#!/usr/bin/env bash
# The ParaView output read back with VTK's own readers (read_frames.py); exits 77 (skipped, saying
# why) where no python3 imports VTK (Debian's python3-vtk9, which scripts/install-deps installs).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if ! python=$("$here/find-python-vtk"); then
  echo "SKIPPED: the ParaView read-back needs python3-vtk9 (scripts/install-deps)" >&2
  exit 77
fi
PYTHONDONTWRITEBYTECODE=1 exec "$python" "$here/read_frames.py" "$1"
