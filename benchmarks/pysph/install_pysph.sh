# PySPH 1.0b2 in its own virtual environment, shared by compare.sh and dam_break_2d.sh:
#
#   source benchmarks/pysph/install_pysph.sh
#   install_pysph "$venv" "$python" || exit 1
#
# Does nothing if "$venv/bin/python" already imports pysph. PySPH 1.0b2 builds against the
# packages below; it must be built without build isolation so that it sees them (Cython
# compiles it: about 6.5 minutes the first time, about 20 s with pip's wheel cache warm).
install_pysph() {
    local venv="$1" python="${2:-python3}"
    "$venv/bin/python" -c "import pysph" 2>/dev/null && return 0
    command -v "$python" >/dev/null \
        || { echo "no '$python' to create the venv (set PYTHON)" >&2; return 1; }
    echo "== installing PySPH 1.0b2 into $venv"
    "$python" -m venv "$venv" \
        || { echo "could not create the venv $venv (python3-venv missing?)" >&2; return 1; }
    "$venv/bin/pip" install --quiet --upgrade pip \
        || { echo "upgrading pip in $venv failed" >&2; return 1; }
    "$venv/bin/pip" install --quiet "numpy>=2,<3" Cython mako Beaker pytools setuptools wheel \
        cyarray compyle || { echo "installing PySPH's build dependencies failed" >&2; return 1; }
    "$venv/bin/pip" install --quiet --no-build-isolation pysph==1.0b2 \
        || { echo "installing pysph==1.0b2 failed" >&2; return 1; }
    "$venv/bin/python" -c "import pysph" \
        || { echo "pysph does not import from $venv" >&2; return 1; }
}
