# Sourced by scripts/main, scripts/test and scripts/shell: builds (once) and activates the project's environment.
#   1. .venv: a CPython 3.11 virtual environment with the pinned packages of requirements.txt
#      and constraints.txt (re-installed only when one of those files changes);
#   2. the repair of the ROS 2 wheels' CMake exports (see repair_ros_wheels.py);
#   2b. .venv-reference: the muscle-geometry reference model (MyoSuite's MuJoCo arm) that
#      tools/fit_muscle_geometry.py and the tests compare against; never imported at run time;
#   3. colcon build of ros_ws (re-run only when a file under ros_ws/src changes);
#   4. sources ros_ws/install/setup.bash;
#   5. turns Rerun's usage analytics off for this user (pitch_analysis/core/rerun_analytics.py).
# All but Rerun's per-user config (step 5) is written inside the repository; nothing needs root.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
PYTHON_BIN="${PITCH_PYTHON:-python3.11}"

_log() { printf '[setup] %s\n' "$*" >&2; }

_hash_of() { cat "$@" | sha256sum | cut -d' ' -f1; }

if [ ! -x "$VENV/bin/python" ]; then
  _log "creating $VENV with $($PYTHON_BIN --version)"
  "$PYTHON_BIN" -m venv "$VENV"
fi

# _install PYTHON ARGS...: pip install ARGS into PYTHON's environment. uv installs the same pinned
# set about 5 times faster (measured 2026-12-23: 15 s against 82 s on two cores; docs/decisions.md),
# trusting the system's certificates as pip's configuration may; where uv fails, pip does it.
# uv lives in .venv, its cache in the repository.
_install() {
  local python="$1"
  shift
  [ -x "$VENV/bin/uv" ] || "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check uv==0.13.15 || true
  if [ -x "$VENV/bin/uv" ] && UV_CACHE_DIR="$ROOT/.uv-cache" "$VENV/bin/uv" pip install --quiet --system-certs \
      --python "$python" "$@"; then
    return 0
  fi
  _log "uv could not install; pip installs instead"
  "$python" -m pip install --quiet --disable-pip-version-check "$@"
}

deps_hash="$(_hash_of "$ROOT/requirements.txt" "$ROOT/constraints.txt" "$ROOT/scripts/repair_ros_wheels.py")"
if [ "$(cat "$VENV/.deps_hash" 2>/dev/null)" != "$deps_hash" ]; then
  _log "installing pinned packages (first run: under a minute)"
  _install "$VENV/bin/python" -r "$ROOT/requirements.txt" -c "$ROOT/constraints.txt"
  "$VENV/bin/python" "$ROOT/scripts/repair_ros_wheels.py" "$VENV"
  echo "$deps_hash" > "$VENV/.deps_hash"
fi

REFERENCE_VENV="$ROOT/.venv-reference"
reference_hash="$(_hash_of "$ROOT/tools/requirements-fit.txt")"
if [ "$(cat "$REFERENCE_VENV/.deps_hash" 2>/dev/null)" != "$reference_hash" ]; then
  _log "installing the muscle-geometry reference model into $REFERENCE_VENV"
  [ -x "$REFERENCE_VENV/bin/python" ] || "$PYTHON_BIN" -m venv "$REFERENCE_VENV"
  # --no-deps: MyoSuite's own requirements (gymnasium, torch...) are not needed to read its model.
  _install "$REFERENCE_VENV/bin/python" --no-deps -r "$ROOT/tools/requirements-fit.txt"
  echo "$reference_hash" > "$REFERENCE_VENV/.deps_hash"
fi

# shellcheck disable=SC1091
source "$VENV/bin/activate"
# The ROS wheels install their share/ (ament index, CMake configs) under the venv prefix.
export AMENT_PREFIX_PATH="$VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$VENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"

WS="$ROOT/ros_ws"
src_hash="$( (cd "$WS/src" && find . -type f ! -name '*.pyc' -print0 | sort -z | xargs -0 sha256sum) | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$WS/install/.src_hash" 2>/dev/null)" != "$src_hash-$deps_hash" ]; then
  # One build at a time: two shells set up at once would race on the same build tree (a
  # symlink-install's "File exists"). The second waits, then finds the tree built.
  mkdir -p "$WS/build"
  exec 9>"$WS/build/.setup.lock"
  flock 9
  if [ "$(cat "$WS/install/.src_hash" 2>/dev/null)" != "$src_hash-$deps_hash" ]; then
    _log "colcon build of ros_ws"
    # A symlink-install links each source file into build/ and install/: a file removed from
    # src/ leaves a dangling link that the next build would try to copy.
    find "$WS/build" "$WS/install" -xtype l -delete 2>/dev/null || true
    (cd "$WS" && colcon --log-base log build --symlink-install \
        --event-handlers console_cohesion- status- summary+ \
        --cmake-args -DPython3_EXECUTABLE="$VENV/bin/python" -DBUILD_TESTING=OFF >&2)
    echo "$src_hash-$deps_hash" > "$WS/install/.src_hash"
  fi
  exec 9>&-
fi

# colcon's setup scripts read unset variables: relax -u while sourcing.
set +u
# shellcheck disable=SC1091
source "$WS/install/setup.bash"
set -u
export PITCH_ROOT="$ROOT"
# Rerun's usage analytics off for this user (its one opt-out; PITCH_RERUN_ANALYTICS=1 keeps the user's setting).
python -m pitch_analysis.core.rerun_analytics || true
