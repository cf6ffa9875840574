#!/usr/bin/env python3
"""webdataset_reads.py: the real webdataset library reads sdgc's stream
and tar files as they are, one sample a frame (a view), and each sample
is the folder run's frame: its files' bytes and its manifest line.

The office example with every output, and the stereo example, are
rendered small by the real sdgc into a folder (the reference), and then
  - `-o -` is read as it is written, through webdataset's pipe: URL: the
    samples come in frame order, keyed 00000000... (with views
    00000000_left...), each with exactly rgb.png, semantic.png,
    instance.png, depth.exr, normal.exr and json, every field the bytes
    of the reference's file and its json the reference's manifest line,
    byte for byte; the PNGs decode with PIL to the image's size (the
    masks to their ids) and the EXRs with OpenEXR where it is installed;
  - webdataset's own decoders decode every field: json to the line's
    object, and depth as .npy (output.depth: npy) to the EXR's floats;
  - tar files of 2 frames ('%06d.tar', --frames-per-tar 2), read with
    webdataset's brace notation, give the same samples; written by two
    shards (--shard 0/2, 1/2) into one folder they are the single run's
    bytes, and so are a stopped run's, resumed;
  - tar x of the stream gives the reference's files and manifest, byte
    for byte; tar x of the tar files into one folder gives them too, and
    sdgc-merge joins their manifests into the reference's.
webdataset and Pillow come from PyPI (scripts/setup installs them); when
either is missing the test exits 77, which meson reports as skipped."""
import glob
import io
import json
import os
import signal
import subprocess
import sys
import tarfile
import tempfile
import time

SKIP = 77
SDGC = os.environ["SDGC"]
MERGE = os.environ["SDGC_MERGE"]
ROOT = os.environ["SDGC_SOURCE_ROOT"]
OFFICE = os.path.join(ROOT, "examples", "office", "scene.yaml")
STEREO = os.path.join(ROOT, "examples", "stereo", "scene.yaml")
SMALL = ["--set", "render.resolution=[64, 48]", "--set", "render.subframes=1"]
EVERY_OUTPUT = ["--set", "output.write=[rgb, semantic, instance, depth, normal]"]
FIELDS = {"rgb.png", "semantic.png", "instance.png", "depth.exr", "normal.exr", "json"}
FRAMES = 5

try:
    import numpy as np
    import webdataset as wds
    from PIL import Image
except ImportError as error:
    print(f"SKIP: {error}; `pip install webdataset Pillow numpy` to run this test")
    sys.exit(SKIP)
try:
    import OpenEXR
except ImportError:
    OpenEXR = None


def sdgc(*args, **kwargs):
    return subprocess.run([SDGC, *args], check=True, stdout=kwargs.pop("stdout", subprocess.DEVNULL),
                          stderr=subprocess.DEVNULL, **kwargs)


def command(scene, *args):
    """The shell words of an sdgc run, for webdataset's pipe: URL."""
    return " ".join(f"'{word}'" for word in [SDGC, scene, *SMALL, *args])


def reference_lines(folder):
    return open(os.path.join(folder, "frames.jsonl"), "rb").read().splitlines(keepends=True)


def check_sample(sample, line, folder, fields):
    """Every field of the sample is the reference's file, its json the
    line; the images decode."""
    frame = json.loads(line)
    assert set(sample) - {"__key__", "__url__", "__local_path__"} == fields, sorted(sample)
    assert sample["json"] == line, f"{sample['__key__']}: its json is not the manifest line"
    for field in fields - {"json"}:
        kind = field.split(".")[0]
        want = open(os.path.join(folder, frame["files"][kind]), "rb").read()
        assert sample[field] == want, f"{sample['__key__']}.{field} is not {frame['files'][kind]}"
    size = (frame["camera"]["width"], frame["camera"]["height"])
    rgb = Image.open(io.BytesIO(sample["rgb.png"]))
    assert rgb.mode == "RGB" and rgb.size == size, (rgb.mode, rgb.size)
    for mask in ("semantic.png", "instance.png"):
        ids = np.asarray(Image.open(io.BytesIO(sample[mask])))
        assert ids.shape == size[::-1], (mask, ids.shape)
    instances = {i["id"] for i in frame["instances"] if i["pixels"] > 0}
    assert set(np.unique(np.asarray(Image.open(io.BytesIO(sample["instance.png"]))))) - {0} == instances
    if OpenEXR and "depth.exr" in fields:
        depth = OpenEXR.File(io.BytesIO(sample["depth.exr"])).channels()["Y"].pixels
        assert depth.shape == size[::-1] and depth.dtype == np.float32


def check_samples(samples, folder, keys, fields=FIELDS):
    lines = reference_lines(folder)
    assert [s["__key__"] for s in samples] == keys, [s["__key__"] for s in samples]
    assert len(samples) == len(lines)
    for sample, line in zip(samples, lines):
        check_sample(sample, line, folder, fields)


def same_files(a, b, names):
    for name in names:
        assert open(os.path.join(a, name), "rb").read() == open(os.path.join(b, name), "rb").read(), name


def extracted_matches(folder, reference):
    """Every file of the reference is in the extracted folder, the same bytes."""
    for path in glob.glob(os.path.join(reference, "**", "*"), recursive=True):
        if os.path.isfile(path):
            name = os.path.relpath(path, reference)
            if name != "frames.jsonl" or os.path.exists(os.path.join(folder, name)):
                same_files(folder, reference, [name])


def stream(root, ref):
    url = "pipe:" + command(OFFICE, *EVERY_OUTPUT, "-n", str(FRAMES), "-o", "-")
    samples = list(wds.WebDataset(url, shardshuffle=False))
    check_samples(samples, ref, [f"{i:08d}" for i in range(FRAMES)])
    # The same stream, into a file and extracted.
    tar = os.path.join(root, "stream.tar")
    with open(tar, "wb") as out:
        sdgc(OFFICE, *SMALL, *EVERY_OUTPUT, "-n", str(FRAMES), "-o", "-", stdout=out)
    # Every entry dated 0 and owned by no one; the folder's names and the
    # dataset's files are hard links, the samples and __meta__/ files.
    with tarfile.open(tar) as archive:
        for member in archive.getmembers():
            assert (member.mtime, member.uid, member.gid, member.uname, member.gname) == (0, 0, 0, "", ""), \
                member.name
            sample = member.name.startswith("__meta__/") or member.name[0].isdigit()
            assert member.isdir() or (member.isfile() if sample else member.islnk()), member.name
    untarred = os.path.join(root, "untarred")
    os.mkdir(untarred)
    subprocess.run(["tar", "-x", "-f", tar, "-C", untarred], check=True)
    extracted_matches(untarred, ref)
    same_files(untarred, ref, ["frames.jsonl", "classes.json", "dataset.json"])


def decoded(root, ref):
    """webdataset's decoders: json to the line's object, .npy depth to the
    EXR's floats (as the .npy of a folder run holds them)."""
    npy = os.path.join(root, "npy")
    sdgc(OFFICE, *SMALL, "--set", "output.depth=npy", "-n", str(FRAMES), "-o", npy)
    url = "pipe:" + command(OFFICE, "--set", "output.depth=npy", "-n", str(FRAMES), "-o", "-")
    samples = list(wds.WebDataset(url, shardshuffle=False).decode())
    for sample, line in zip(samples, reference_lines(npy)):
        frame = json.loads(line)
        assert sample["json"] == frame
        depth = sample["depth.npy"]
        want = np.load(os.path.join(npy, frame["files"]["depth"]))
        assert depth.dtype == np.float32 and np.array_equal(depth.view(np.uint32), want.view(np.uint32))
        if OpenEXR:
            exr = OpenEXR.File(os.path.join(ref, frame["files"]["depth"].replace(".npy", ".exr")))
            assert np.array_equal(depth.view(np.uint32), exr.channels()["Y"].pixels.view(np.uint32))
    assert len(samples) == FRAMES


def tar_files(root, ref):
    """Tar files of 2 frames: the same samples, from any pieces."""
    names = ["000000.tar", "000001.tar", "000002.tar"]
    args = [*SMALL, *EVERY_OUTPUT, "-n", str(FRAMES), "--frames-per-tar", "2"]
    single = os.path.join(root, "single")
    sdgc(OFFICE, *args, "-o", os.path.join(single, "%06d.tar"))
    assert sorted(os.listdir(single)) == names + ["classes.json", "dataset.json"], os.listdir(single)
    samples = list(wds.WebDataset(os.path.join(single, "{000000..000002}.tar"), shardshuffle=False))
    check_samples(samples, ref, [f"{i:08d}" for i in range(FRAMES)])

    pieces = os.path.join(root, "pieces")
    for shard in ("0/2", "1/2"):
        sdgc(OFFICE, *args, "--shard", shard, "-o", os.path.join(pieces, "%06d.tar"))
    same_files(single, pieces, names)

    # Stopped by SIGINT once its first tar file is in place, then
    # resumed: the bytes of an uninterrupted run.
    longer = [*SMALL, "-n", "30", "--frames-per-tar", "2"]
    whole, stopped = os.path.join(root, "whole"), os.path.join(root, "stopped")
    sdgc(OFFICE, *longer, "-o", os.path.join(whole, "%06d.tar"))
    run = subprocess.Popen([SDGC, OFFICE, *longer, "-o", os.path.join(stopped, "%06d.tar")],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    while not os.path.exists(os.path.join(stopped, "000000.tar")) and run.poll() is None:
        time.sleep(0.01)
    run.send_signal(signal.SIGINT)
    run.wait()
    kept = len(glob.glob(os.path.join(stopped, "*.tar")))
    assert not glob.glob(os.path.join(stopped, ".*.tmp")), os.listdir(stopped)
    sdgc(OFFICE, *longer, "--resume", "-o", os.path.join(stopped, "%06d.tar"))
    same_files(whole, stopped, sorted(os.listdir(whole)))
    print(f"stopped with {kept} of 15 tar files in place, resumed to the uninterrupted bytes")

    untarred = os.path.join(root, "untarred-files")
    os.mkdir(untarred)
    for name in names:
        subprocess.run(["tar", "-x", "-f", os.path.join(single, name), "-C", untarred], check=True)
    extracted_matches(untarred, ref)
    subprocess.run([MERGE, "-n", str(FRAMES), untarred], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    same_files(untarred, ref, ["frames.jsonl"])


def views(root):
    """With several cameras each view is a sample of its own."""
    ref = os.path.join(root, "stereo")
    sdgc(STEREO, *SMALL, "-n", "2", "-o", ref)
    cameras = json.load(open(os.path.join(ref, "dataset.json")))["views"]
    samples = list(wds.WebDataset("pipe:" + command(STEREO, "-n", "2", "-o", "-"), shardshuffle=False))
    keys = [f"{i:08d}_{view}" for i in range(2) for view in cameras]
    check_samples(samples, ref, keys, {"rgb.png", "semantic.png", "instance.png", "depth.exr", "json"})


def main():
    with tempfile.TemporaryDirectory() as root:
        ref = os.path.join(root, "ref")
        sdgc(OFFICE, *SMALL, *EVERY_OUTPUT, "-n", str(FRAMES), "-o", ref)
        stream(root, ref)
        decoded(root, ref)
        tar_files(root, ref)
        views(root)
    print(f"PASS: webdataset {wds.__version__} reads the stream, the tar files and the views, "
          "every sample the folder run's frame")


if __name__ == "__main__":
    main()
