#!/bin/sh
# Copies docs/ and sim/ of SOURCE_DIR to SCRATCH, gives the simulation core an
# include of the server (a layer above it), and runs the layering check on the
# copy: it must fail and name the file, the line and the include.
#   layering_wrong_include.sh LAYERING_TESTS SOURCE_DIR SCRATCH
set -eu
tests=$1 src=$2 scratch=$3
rm -rf "$scratch"
mkdir -p "$scratch"
cp -r "$src/docs" "$src/sim" "$scratch/"
printf '#include "midsize/server/match_server.hpp"\n' >> "$scratch/sim/src/simulation.cpp"
exec "$tests" --gtest_filter=Layering.NoLibraryIncludesOneItMayNot "$scratch"
