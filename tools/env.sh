# Environment of every make target: the venv, the ROS 2 wheels' prefix and the colcon install.
# Sourced by bash (`source tools/env.sh`); safe to source twice.
_polywear_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export VIRTUAL_ENV="${_polywear_root}/.venv"
export PATH="${VIRTUAL_ENV}/bin:${PATH}"
# The ROS 2 wheels install their ament index and CMake configs into the venv prefix; the wheels'
# bootstrapper does not set AMENT_PREFIX_PATH, so we do.
case ":${AMENT_PREFIX_PATH:-}:" in
  *":${VIRTUAL_ENV}:"*) ;;
  *) export AMENT_PREFIX_PATH="${VIRTUAL_ENV}${AMENT_PREFIX_PATH:+:${AMENT_PREFIX_PATH}}" ;;
esac
case ":${CMAKE_PREFIX_PATH:-}:" in
  *":${VIRTUAL_ENV}:"*) ;;
  *) export CMAKE_PREFIX_PATH="${VIRTUAL_ENV}${CMAKE_PREFIX_PATH:+:${CMAKE_PREFIX_PATH}}" ;;
esac
if [ -f "${_polywear_root}/install/setup.bash" ]; then
  # shellcheck disable=SC1091
  COLCON_TRACE= source "${_polywear_root}/install/setup.bash"
fi
export MPLBACKEND="${MPLBACKEND:-Agg}"
# numba writes its compiled kernels (cache=True) here, so that every process after the first
# loads them instead of compiling (make clean removes it; .ci/run starts from an empty one).
# numba checks only the source file of the cached function, not the helpers inlined into it
# (the RK4 loop, the contact functions), so the folder is keyed by a hash of every source that
# holds kernels: an edit anywhere there starts a new cache instead of loading stale kernels.
_polywear_kernels="$(cd "${_polywear_root}" && find polywear_ros/physics \
  polywear_ros/programs/prediction/accumulate.py -name '*.py' 2>/dev/null | LC_ALL=C sort \
  | xargs cat 2>/dev/null | sha1sum | cut -c1-12)"
# A folder set from outside is kept, except one of ours from an earlier `source` (stale hash).
case "${NUMBA_CACHE_DIR:-}" in
  "" | "${_polywear_root}/.cache/numba/"*)
    export NUMBA_CACHE_DIR="${_polywear_root}/.cache/numba/${_polywear_kernels}" ;;
esac
unset _polywear_kernels
# The linear algebra here is many small systems (FRFs, linearizations); OpenBLAS threads only
# contend with numba's and with each other on a 2-core machine (an FRF took 20-30 s threaded,
# 1 s single-threaded). Override by setting it before sourcing.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
unset _polywear_root
