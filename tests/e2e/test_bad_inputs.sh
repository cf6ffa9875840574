#!/usr/bin/env bash
# test_bad_inputs.sh: bad input always gets a clear answer from the real
# programs: the expected exit status and, exactly, the expected first line
# of the error.
#
#   tests/dsl/bad/NAME.yaml       a scene; NAME.expect is its first line
#                                 (sdgc exits 65); NAME.args, if there,
#                                 holds more options for sdgc (a lowered
#                                 --limit)
#   tests/bad/manifests/NAME.jsonl   a manifest, read by a companion tool
#                                 (sdgc-split); NAME.expect holds the exit
#                                 status, then the first line
# Every case runs; the failures are listed together.
set -uo pipefail
root=${SDGC_SOURCE_ROOT:?} sdgc=${SDGC:?} split=${SDGC_SPLIT:?}
work=$(mktemp -d /tmp/sdgc-bad-XXXXXX)
trap 'rm -rf "$work"' EXIT
cases=0 failures=0

check() { # check NAME WANT_STATUS GOT_STATUS WANT_LINE GOT_LINE
	cases=$((cases + 1))
	if [ "$2" != "$3" ] || [ "$4" != "$5" ]; then
		failures=$((failures + 1))
		printf 'FAIL %s\n  want %s: %s\n  got  %s: %s\n' "$1" "$2" "$4" "$3" "$5"
	fi
}

# Scenes, through sdgc, with paths as the .expect files give them. Mesh
# files are imported under a time limit (20 s by default); no case here is
# about that limit (tests/dsl/test_meshes.c is), and on a machine loaded
# by the sanitizer builds' parallel tests an importer can take longer than
# 20 s, so the cases get a limit that only a hang reaches.
export SDGC_IMPORT_SECONDS=300
cd "$root"
for scene in tests/dsl/bad/*.yaml; do
	args=()
	[ -f "${scene%.yaml}.args" ] && read -r -a args < "${scene%.yaml}.args"
	"$sdgc" "$scene" -n 1 -o "$work/out" "${args[@]}" > /dev/null 2> "$work/err"
	got=$?
	check "$scene" 65 "$got" "$(cat "${scene%.yaml}.expect")" "$(head -n 1 "$work/err")"
done

# Manifests, through a companion tool, in a dataset folder of their own.
mkdir -p "$work/ds"
printf '%s\n' '{"classes":[{"name":"background","id":0},{"name":"unlabeled","id":255}],"background":0,"unlabeled":255}' \
	> "$work/ds/classes.json"
for manifest in "$root"/tests/bad/manifests/*.jsonl; do
	cp "$manifest" "$work/ds/frames.jsonl"
	(cd "$work/ds" && "$split" . --train 1 > /dev/null 2> "$work/err")
	got=$?
	expect=${manifest%.jsonl}.expect
	check "${manifest#"$root"/}" "$(sed -n 1p "$expect")" "$got" "$(sed -n 2p "$expect")" "$(head -n 1 "$work/err")"
done

# Names that are not regular files, made here (git keeps no FIFOs): the
# readers refuse them at once and never wait on one. Each runs under a
# timeout, so a reader that waits fails the case instead of the suite.
odd=$work/odd
mkdir -p "$odd/folder.png" "$odd/folder.yaml"
mkfifo "$odd/fifo.png" "$odd/fifo.obj" "$odd/fifo.yaml" "$odd/fifo.mtl"
printf 'mtllib fifo.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > "$odd/fifo_mtllib.obj"
printf 'newmtl paint\nmap_Kd fifo.png\n' > "$odd/fifo_texture.mtl"
printf 'mtllib fifo_texture.mtl\nusemtl paint\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n' \
	> "$odd/fifo_texture.obj"
odd_case() { # odd_case NAME SECTION FIRST_LINE: a scene of SECTION, checked
	printf 'classes: {background: 0, unlabeled: 255}\ncamera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n%s\n' \
		"$2" > "$odd/$1.yaml"
	timeout -s KILL 30 "$sdgc" "$odd/$1.yaml" --check > /dev/null 2> "$work/err"
	local got=$?
	check "$1 (made by test_bad_inputs.sh)" 65 "$got" "$3" "$(head -n 1 "$work/err")"
}
odd_case texture_folder 'materials: {m: {diffuse: [1, 1, 1], texture: folder.png}}' \
	"$odd/texture_folder.yaml:3:46: error: the folder '$odd/folder.png' for materials.m.texture holds no image (.png, .jpg, .jpeg, .exr, .hdr, .tif, .tiff)"
odd_case texture_fifo 'materials: {m: {diffuse: [1, 1, 1], texture: fifo.png}}' \
	"$odd/texture_fifo.yaml:3:46: error: cannot read the image for materials.m.texture: $odd/fifo.png: it is a FIFO, not a file"
odd_case dome_device 'lights: [{dome: {radiance: 1, image: /dev/zero}}]' \
	"$odd/dome_device.yaml:3:38: error: cannot read the image for lights[0].dome.image: /dev/zero: it is a device, not a file"
odd_case mesh_fifo 'assets: {a: {mesh: fifo.obj}}' \
	"$odd/mesh_fifo.yaml:3:20: error: cannot open mesh file '$odd/fifo.obj': it is a FIFO, not a file"
odd_case mesh_texture_fifo 'assets: {a: {mesh: fifo_texture.obj}}' \
	"$odd/mesh_texture_fifo.yaml:3:20: error: cannot read the texture that mesh file '$odd/fifo_texture.obj' names: $odd/fifo.png: it is a FIFO, not a file"
odd_case mesh_mtllib_fifo 'assets: {a: {mesh: fifo_mtllib.obj}}' \
	"$odd/mesh_mtllib_fifo.yaml:3:20: error: cannot import $odd/fifo_mtllib.obj: its material file $odd/fifo.mtl (mtllib) is a FIFO, not a file"
# Every YAML node counts against yaml_nodes, not only alias copies: a
# plain list of 200 000 items stops at the node past the bound.
{ printf 'classes: {background: 0, unlabeled: 255}\ncamera: {position: [0, 1, 3], look_at: [0, 0, 0]}\nobjects:\n'
	yes '  - 0' | head -n 200000; } > "$odd/many_nodes.yaml"
"$sdgc" "$odd/many_nodes.yaml" --check > /dev/null 2> "$work/err"
check "many_nodes (made by test_bad_inputs.sh)" 65 $? \
	"$odd/many_nodes.yaml:99983:5: error: the scene has more than 100000 YAML nodes (raise the limit with --limit yaml_nodes=N)" \
	"$(head -n 1 "$work/err")"
# blocked_in_fifo_open PID: wait (up to 30 s) until PID's child is blocked
# opening a FIFO. A fixed sleep is not enough: on a loaded machine the
# dynamic loader alone can outlast it, and a SIGTERM that comes before
# sdgc's handlers are installed kills it silently (143, no message).
blocked_in_fifo_open() {
	local tries=0 child
	while [ "$tries" -lt 300 ]; do
		read -r child _ < "/proc/$1/task/$1/children" 2> /dev/null
		case "$(cat "/proc/$child/wchan" 2> /dev/null)" in
		wait_for_partner | fifo_open) return 0 ;;
		esac
		sleep 0.1
		tries=$((tries + 1))
	done
}
# The scene itself: a folder is refused; a FIFO may be a real scene
# (sdgc <(make-scene)), so opening one waits for a writer, as cat would,
# and SIGTERM ends the wait with 143.
"$sdgc" "$odd/folder.yaml" --check > /dev/null 2> "$work/err"
check "scene that is a folder" 65 $? "$odd/folder.yaml: error: cannot read the scene: Is a directory" \
	"$(head -n 1 "$work/err")"
timeout -s KILL 30 "$sdgc" "$odd/fifo.yaml" --check > /dev/null 2> "$work/err" &
waiting=$!
blocked_in_fifo_open "$waiting"
kill -TERM "$waiting"
wait "$waiting"
check "SIGTERM while the scene FIFO waits for a writer" 143 $? "$odd/fifo.yaml: error: cannot open the scene: Interrupted system call" \
	"$(head -n 1 "$work/err")"

# Limits: a run that would need more memory than --max-memory allows is
# refused before anything is built or written.
cd "$root"
"$sdgc" examples/office/scene.yaml -n 1 --max-memory 8M -o "$work/big" > /dev/null 2> "$work/err"
got=$?
check "--max-memory 8M" 65 "$got" "limit named" "$(grep -o 'more than the 8 MiB of --max-memory' "$work/err" | sed 's/.*/limit named/')"
[ ! -e "$work/big" ] || check "--max-memory writes nothing" 0 1 "" ""

# Every limit names itself and how to raise it, and raising it lets the
# input through.
limit_case() { # limit_case STATUS MESSAGE ARGS...: sdgc ARGS exits STATUS, first line has MESSAGE
	local want=$1 message=$2
	shift 2
	"$sdgc" "$@" > /dev/null 2> "$work/err"
	local got=$?
	check "sdgc $*" "$want" "$got" "$message" "$(head -n 1 "$work/err" | grep -o -F -- "$message")"
}
limit_case 65 "is above the limit of 100 (raise it with --limit resolution=N)" \
	examples/office/scene.yaml --check --limit resolution=100
limit_case 65 "above the limit of 100 (raise it with --limit triangles=N)" \
	examples/office/scene.yaml --check --limit triangles=100
limit_case 65 "(raise it with --limit mesh_vertices=N)" \
	examples/office-meshes/scene.yaml --check --limit mesh_vertices=3
limit_case 65 "texels is above the limit of 4 (raise it with --limit texture_pixels=N)" \
	examples/office-meshes/scene.yaml --check --limit texture_pixels=4
limit_case 65 "(raise it with --limit subframes=N)" tests/dsl/bad/subframes_range.yaml --check
limit_case 0 "" tests/dsl/bad/subframes_range.yaml --check --limit subframes=200000
limit_case 2 "--limit: no limit named 'pixels'" examples/office/scene.yaml --limit pixels=1
limit_case 2 "-o expects a folder, or '-' for a tar stream: the name is empty" \
	examples/minimal/scene.yaml -n 1 -o ""

echo "$((cases - failures)) of $cases bad inputs answered as expected"
[ "$failures" -eq 0 ] && [ "$cases" -ge 60 ]
