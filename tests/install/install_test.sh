#!/usr/bin/env bash
# midsize as a user installs it: `cmake --install` of the built tree into a
# fresh prefix, the example bot built out of tree against that prefix with
# find_package(midsize), played against the installed server; the installed
# programs read the installed config; `cpack -G DEB` makes a Debian package
# whose control data and contents are what they should be (not installed).
#   install_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
work=$2
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
fail() { echo "install test: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/midsize-server bin/midsize-agilo bin/midsize-match bin/midsize-replay lib/cmake/midsize/midsizeConfig.cmake \
         include/midsize/agents/bot.hpp include/midsize/cli/cli.hpp include/midsize/v1/midsize.pb.h \
         share/midsize/config/matches/default.yaml share/midsize/config/models \
         share/doc/midsize/README.md share/doc/midsize/examples/minimal_bot/CMakeLists.txt; do
  [ -e "$prefix/$f" ] || fail "cmake --install did not install $f"
done

# the installed programs read the installed config, not the source tree's
sed -i 's/^  name: .*/  name: installed-default/' "$prefix/share/midsize/config/matches/default.yaml"
grep -q "installed-default" "$prefix/share/midsize/config/matches/default.yaml" || fail "cannot mark the installed config"
env -u MIDSIZE_CONFIG_DIR "$prefix/bin/midsize-sim" --duration 0.1 | grep -q "installed-default" \
  || fail "the installed midsize-sim does not read PREFIX/share/midsize/config"

# the Python client package, installed where Debian's python3 looks (with the prefix on PYTHONPATH)
version=$(PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
  'import midsize, midsize.v1.team_pb2, midsize.v1.log_pb2; print(midsize.__version__)') \
  || fail "the installed Python package does not import"
[ "$version" = "0.1.0" ] || fail "the installed Python package says version '$version'"

# the example bot, out of tree, against the installed package
cmake -S "$prefix/share/doc/midsize/examples/minimal_bot" -B "$work/bot" -G Ninja \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$work/bot-configure.log" \
  || { cat "$work/bot-configure.log" >&2; fail "find_package(midsize) failed"; }
cmake --build "$work/bot" > "$work/bot-build.log" 2>&1 || { tail -30 "$work/bot-build.log" >&2; fail "the example bot does not build"; }

cat > "$work/lone.yaml" <<'YAML'
match: {name: lone, seed: 7, mode: sync, duration_s: 4}
referee: {mode: off}
teams:
  - name: Solo
    robots:
      - {number: 2, type: agilo, start: [-2, 0, 0]}
  - name: Parked
    robots: []
YAML
exec 3< <("$prefix/bin/midsize-server" --config "$work/lone.yaml" --port 0 --no-record --no-http --join-timeout 30 2> "$work/server.err")
server_pid=$!
read -r ready <&3 || fail "the installed server did not start: $(cat "$work/server.err")"
listen=$(sed -n 's/.* listen=\([^ ]*\).*/\1/p' <<< "$ready")
token=$(sed -n 's/.* token0=\([^ ]*\).*/\1/p' <<< "$ready")
[ -n "$listen" ] && [ -n "$token" ] || fail "no address or token in: $ready"
"$work/bot/minimal_bot" --server "$listen" --team Solo --number 2 --token "$token" 2> "$work/bot.err" \
  || fail "the out-of-tree bot failed: $(cat "$work/bot.err")"
grep -q "played" "$work/bot.err" || fail "the bot did not play: $(cat "$work/bot.err")"
summary=$(cat <&3)
wait "$server_pid" || fail "the installed server failed: $(cat "$work/server.err")"
grep -q "match 'lone' ended" <<< "$summary" || fail "no end of match in: $summary"

# a Debian package of the same tree, inspected, not installed
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/deb" > "$work/cpack.log" 2>&1) \
  || { tail -20 "$work/cpack.log" >&2; fail "cpack -G DEB failed"; }
deb=$(ls "$work"/deb/*.deb | head -1)
[ -f "$deb" ] || fail "cpack wrote no .deb"
info=$(dpkg-deb --info "$deb")
grep -q "Package: midsize" <<< "$info" || fail "dpkg-deb --info: no package name: $info"
grep -q "Version: 0.1.0" <<< "$info" || fail "dpkg-deb --info: no version: $info"
grep -q "Depends:.*python3-protobuf" <<< "$info" || fail "dpkg-deb --info: no dependencies: $info"
contents=$(dpkg-deb --contents "$deb")
for f in ./usr/bin/midsize-server ./usr/lib/cmake/midsize/midsizeConfig.cmake ./usr/include/midsize/agents/bot.hpp \
         ./usr/share/midsize/config/matches/default.yaml ./usr/lib/python3/dist-packages/midsize/client.py \
         ./usr/lib/python3/dist-packages/midsize/v1/team_pb2.py ./usr/share/doc/midsize/examples/python/bot.py; do
  grep -q " $f\$" <<< "$contents" || fail "dpkg-deb --contents: no $f"
done
echo "install test: installed, built the bot out of tree, played it, packaged $(basename "$deb")"
