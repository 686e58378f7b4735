#!/usr/bin/env bash
# Builds and runs time_pinocchio.cpp against the C++ headers and libraries that the `pin`
# wheel installs (its cmeel prefix), with Eigen from Debian's libeigen3-dev. The compile
# definitions are those of the wheel's CMake config (pinocchioTargets.cmake).
set -euo pipefail
venv=${VENV:-/work/oracle-venv}
prefix=$(echo "$venv"/lib/python3*/site-packages/cmeel.prefix)
out=${TMPDIR:-/tmp}/time_pinocchio
g++ -O3 -DNDEBUG -std=c++17 \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
    -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
    -I"$prefix/include" -I/usr/include/eigen3 "$(dirname "$0")/time_pinocchio.cpp" \
    -L"$prefix/lib" -lpinocchio_default -Wl,-rpath,"$prefix/lib" -o "$out"
"$out"
