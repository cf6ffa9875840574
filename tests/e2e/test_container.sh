#!/usr/bin/env bash
# test_container.sh: the Containerfile builds the image the Kubernetes
# example names, and in it the example's command renders the very bytes
# this checkout's build renders.
#
# Builds the image with scripts/container-image (podman; a Debian 12 base
# made with mmdebstrap where no registry is reachable), checks that its
# name is the one k8s_command reads from the example and carries sdgc's
# version, then runs the example's command in the image as two pods of an
# indexed Job would (JOB_COMPLETION_INDEX 0 and 1, --shards 2), with only
# the frame count, the image size and the thread count made small, and
# sdgc-merge after them. The runs are RUN steps of a build on the image
# (podman's chroot isolation), whose /data comes back through
# `podman build --output`: that works where `podman run` cannot start a
# container (no cgroups or rlimits to give it), and runs the image's own
# files, environment and working directory all the same. The merged
# folder must equal a run of this checkout's sdgc, file for file.
# Skipped (exit 77) where podman is not installed.
set -euo pipefail

root=${SDGC_SOURCE_ROOT:?}
sdgc=${SDGC:?}
job=$root/examples/kubernetes/office-indexed-job.yaml

if ! command -v podman >/dev/null 2>&1; then
	echo "SKIP: podman is not installed (apt-get install podman), so no image can be built"
	exit 77
fi
image=$("$root/scripts/container-image")
named=$("${SDGC_K8S_COMMAND:?}" "$job" --image)
[ "$image" = "$named" ] || { echo "FAIL: built $image, the Kubernetes example names $named"; exit 1; }
version=$("$sdgc" --version | awk '{print $2}')
[ "${image##*:}" = "$version" ] || { echo "FAIL: the image's tag ${image##*:} is not sdgc's version $version"; exit 1; }

work=$(mktemp -d /tmp/sdgc-container-XXXXXX)
trap 'rm -rf "$work"' EXIT
small=(--set 'render.resolution=[32, 32]' --set render.subframes=2)

# The example's command as JSON words for RUN, small: the same flags, our
# values for -n, --shards and -j.
mapfile -t args < <("$SDGC_K8S_COMMAND" "$job")
words=()
for ((i = 0; i < ${#args[@]}; i++)); do
	case "${args[i]}" in
	-n) words+=(-n 4); i=$((i + 1)) ;;
	--shards) words+=(--shards 2); i=$((i + 1)) ;;
	-j) words+=(-j 1); i=$((i + 1)) ;;
	-o) out=${args[i + 1]}; words+=(-o "$out"); i=$((i + 1)) ;;
	*) words+=("${args[i]}") ;;
	esac
done
words+=("${small[@]}")
json=$(printf '"%s", ' "${words[@]}")
{
	echo "FROM $image AS pods"
	echo "ENV JOB_COMPLETION_INDEX=0"
	echo "RUN [${json%, }]"
	echo "ENV JOB_COMPLETION_INDEX=1"
	echo "RUN [${json%, }]"
	echo "RUN [\"sdgc-merge\", \"-n\", \"4\", \"$out\"]"
	echo "FROM scratch"
	echo "COPY --from=pods $out /"
} > "$work/Containerfile"
echo "in $image, as two pods:"
grep '^RUN' "$work/Containerfile"
# No layers kept, and the exported stage removed after: the runs leave no
# images behind, while the image's own layers stay cached for the next test.
podman build --isolation=chroot --layers=false --iidfile "$work/iid" -f "$work/Containerfile" \
	-o "type=local,dest=$work/pods" "$work" >&2
podman rmi "$(cat "$work/iid")" > /dev/null

# The same frames from this checkout's build, from the project root as in
# the image's working directory, so dataset.json names the same scene.
(cd "$root" && "$sdgc" examples/office/scene.yaml -n 4 --seed 0 "${small[@]}" -o "$work/here" > /dev/null)
diff -r "$work/here" "$work/pods" -x 'frames.shard-*'
files=$(find "$work/here" -type f | wc -l)
echo "PASS: $image built from the Containerfile; the Kubernetes example's command in it, as two pods" \
	"merged, == this build's run ($files files)"
