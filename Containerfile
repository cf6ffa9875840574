# Containerfile: the image the Kubernetes example runs
# (examples/kubernetes/office-indexed-job.yaml): sdgc on Debian 12.
#
#     scripts/container-image                          # builds the image the example names
#     podman build -t localhost/sdgc:0.1.0 -f Containerfile .   # the same, where docker.io is reachable
#
# The build stage runs the README's set-up in two steps, the Debian
# packages (scripts/setup --packages) and then meson and ninja as
# scripts/setup runs them, here without the tests, and `meson install`.
# The image is Debian 12 with sdgc's run-time libraries, what meson
# installed under /usr/local, and the examples in /sdgc, its working
# directory, so the example's command `sdgc examples/office/scene.yaml ...`
# runs as written.
#
# BASE is any Debian 12 image; scripts/container-image makes one with
# mmdebstrap from Debian's mirror where no image registry is reachable.
ARG BASE=docker.io/library/debian:12

FROM ${BASE} AS build
# The label lets scripts/container-image find this stage's images of
# earlier builds, to remove them.
LABEL org.sdgc.stage=build
# The packages first, from scripts/setup alone, so that their layer is
# reused until the list of packages changes.
COPY scripts/setup /src/scripts/setup
RUN /src/scripts/setup --packages && rm -rf /var/lib/apt/lists/*
COPY . /src
WORKDIR /src
RUN meson setup /build -Dtests=false && ninja -C /build && meson install -C /build --destdir /staged

FROM ${BASE}
LABEL org.sdgc.stage=image
# sdgc's own libraries are static; these are the shared ones its programs
# link (readelf -d), each pulling in what it needs.
RUN apt-get update -qq && \
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        libarchive13 libassimp5 libembree3-3 libgomp1 libjansson4 libopenimageio2.4 \
        libpng16-16 libqhull-r8.0 libxxhash0 libyaml-0-2 && \
    rm -rf /var/lib/apt/lists/*
COPY --from=build /staged/usr/local /usr/local
COPY examples /sdgc/examples
WORKDIR /sdgc
# Every program finds its libraries, and sdgc renders a frame.
RUN ! ldd /usr/local/bin/sdgc* | grep 'not found' && \
    sdgc examples/minimal/scene.yaml -n 1 --set 'render.resolution=[16, 16]' -o /tmp/smoke > /dev/null && \
    rm -rf /tmp/smoke
CMD ["sdgc", "--help"]
