#!/usr/bin/env bash
# test_readonly.sh: a run into a read-only output folder fails clearly and
# leaves what was there as it was: the error names the file and says
# "Read-only file system", the exit status is 74, the manifest keeps its
# lines, and no temporary file is left. A tar stream whose $TMPDIR is
# full names the temporary file that did not fit. The folder is made read-only by a
# read-only bind mount in a private mount namespace (unshare -m), since
# permissions do not stop root; skipped (77) where namespaces are not
# allowed.
set -euo pipefail
root=${SDGC_SOURCE_ROOT:?} sdgc=${SDGC:?}
work=$(mktemp -d /tmp/sdgc-ro-XXXXXX)
trap 'rm -rf "$work"' EXIT
if ! unshare -m true 2>/dev/null; then
	echo "SKIP: no mount namespaces here (unshare -m)"
	exit 77
fi
sed -e 's/resolution: \[512, 512\]/resolution: [16, 16]/' -e 's/subframes: 25/subframes: 1/' \
	"$root/examples/office/scene.yaml" > "$work/office.yaml"
"$sdgc" "$work/office.yaml" -n 3 -o "$work/ds" > /dev/null 2>&1
cp "$work/ds/frames.jsonl" "$work/before.jsonl"

set +e
unshare -m sh -c 'mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" &&
	exec "$2" "$3" -n 6 --resume -o "$1"' sh "$work/ds" "$sdgc" "$work/office.yaml" \
	> /dev/null 2> "$work/err"
status=$?
set -e
[ "$status" -eq 74 ] || { echo "FAIL: exit $status, not 74: $(cat "$work/err")"; exit 1; }
grep -q "^sdgc: $work/ds/.*: Read-only file system$" "$work/err" || { echo "FAIL: message: $(cat "$work/err")"; exit 1; }
cmp "$work/before.jsonl" "$work/ds/frames.jsonl" || { echo "FAIL: the manifest changed"; exit 1; }
[ -z "$(find "$work/ds" -name '*.tmp')" ] || { echo "FAIL: temporary files left"; exit 1; }

# -o - with a full $TMPDIR (a 4 KiB tmpfs): the manifest lines wait in a
# temporary file there, and its ENOSPC is reported as that file's, not as
# standard output's.
mkdir "$work/tmp"
set +e
unshare -m sh -c 'mount -t tmpfs -o size=4k tmpfs "$1" && TMPDIR=$1 exec "$2" "$3" -n 4 -o -' \
	sh "$work/tmp" "$sdgc" "$work/office.yaml" 2> "$work/err-tar" | cat > /dev/null
status=${PIPESTATUS[0]}
set -e
[ "$status" -eq 74 ] || { echo "FAIL: -o -, TMPDIR full: exit $status, not 74: $(cat "$work/err-tar")"; exit 1; }
grep -q "^sdgc: frame [0-9]*: $work/tmp: the tar stream's temporary frames.jsonl: No space left on device$" \
	"$work/err-tar" || { echo "FAIL: -o -, TMPDIR full: message: $(cat "$work/err-tar")"; exit 1; }
echo "PASS: $(head -n 1 "$work/err")"
echo "PASS: $(head -n 1 "$work/err-tar")"
