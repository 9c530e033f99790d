#!/usr/bin/env bash
# with_xvfb.sh COMMAND...: runs COMMAND under an X server of its own and exits with
# COMMAND's code. Xvfb picks a free display and writes its number (-displayfd), so two
# tests never race for one (xvfb-run -a did), and the server's shutdown cannot change the
# result (xvfb-run exited 5 when it could not clean up its temporary directory).
set -u
number=$(mktemp)
trap 'rm -f "$number"' EXIT
Xvfb -displayfd 3 -screen 0 1920x1080x24 -nolisten tcp 3>"$number" 2>/dev/null &
server=$!
for _ in $(seq 200); do
  [ -s "$number" ] && break
  kill -0 "$server" 2>/dev/null || { echo "with_xvfb.sh: Xvfb did not start" >&2; exit 1; }
  sleep 0.05
done
[ -s "$number" ] || { echo "with_xvfb.sh: Xvfb gave no display in 10 s" >&2; kill "$server"; exit 1; }
DISPLAY=":$(tr -d '[:space:]' <"$number")" "$@"
rc=$?
kill "$server" 2>/dev/null
wait "$server" 2>/dev/null
exit "$rc"
