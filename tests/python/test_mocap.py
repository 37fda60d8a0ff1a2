"""The `mocap` Python module against independent truth: hand-computed kinematics, the `mocap`
CLI's own files (positions, windows, retarget, glTF, transfer: byte for byte where the CLI
writes bytes), and real Bandai-Namco clips where they are unpacked.

Run by CTest (`python_module`) with Debian's /usr/bin/python3:
    PYTHONPATH=build/python MOCAP_BIN=build/bin/mocap /usr/bin/python3 -m unittest discover tests/python
"""
import glob
import json
import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np

import mocap

MOCAP = os.environ.get("MOCAP_BIN", "build/bin/mocap")
BANDAI = os.environ.get("MOCAP_BANDAI_DIR", "")
CORPUS = os.environ.get("MOCAP_CORPUS_DIR", "")
THREE = os.environ.get("MOCAP_THREE_DIR", "")

TWO_JOINTS = """HIERARCHY
ROOT Hips
{
 OFFSET 0 0 0
 CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
 JOINT Spine
 {
  OFFSET 0 10 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  End Site
  {
   OFFSET 0 5 0
  }
 }
}
MOTION
Frames: 2
Frame Time: 0.04
1 2 3 0 0 0 0 0 0
1 2 3 90 0 0 0 0 0
"""


def run(*args):
    out = subprocess.run([MOCAP, *args], capture_output=True, text=True)
    if out.returncode != 0:
        raise AssertionError(f"mocap {' '.join(args)}: exit {out.returncode}\n{out.stderr}")
    return out.stdout


def bandai(name):
    path = os.path.join(BANDAI, name)
    if not BANDAI or not os.path.exists(path):
        raise unittest.SkipTest(f"{path} not found; run scripts/unpack-data.sh (../shared/data)")
    return path


class Tmp(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="mocap-py-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def path(self, name):
        return os.path.join(self.dir, name)


class Bvh(Tmp):
    def test_arrays_of_a_hand_made_file(self):
        b = mocap.parse_bvh(TWO_JOINTS, "two.bvh")
        self.assertEqual(b.joint_names, ["Hips", "Spine", "Spine_end"])
        self.assertEqual(b.parents.tolist(), [-1, 0, 1])
        self.assertEqual(b.end_sites, [False, False, True])
        self.assertEqual(b.channels[1], ["Zrotation", "Xrotation", "Yrotation"])
        np.testing.assert_array_equal(b.offsets, [[0, 0, 0], [0, 10, 0], [0, 5, 0]])
        self.assertEqual(b.motion.shape, (2, 9))
        self.assertEqual(b.motion.dtype, np.float64)
        self.assertAlmostEqual(b.fps, 25.0)

    def test_forward_kinematics_by_hand(self):
        # Frame 2 turns the Hips 90 degrees about Z: the spine, 10 up, points along -X.
        p = mocap.parse_bvh(TWO_JOINTS).positions()
        self.assertEqual(p.shape, (2, 3, 3))
        self.assertEqual(p.dtype, np.float32)
        np.testing.assert_allclose(p[0], [[1, 2, 3], [1, 12, 3], [1, 17, 3]], atol=1e-5)
        np.testing.assert_allclose(p[1], [[1, 2, 3], [-9, 2, 3], [-14, 2, 3]], atol=1e-5)

    def test_motion_is_a_view_of_the_document(self):
        b = mocap.parse_bvh(TWO_JOINTS)
        m = b.motion
        self.assertFalse(m.flags["OWNDATA"])
        m[0, 0] = 7.5
        self.assertEqual(b.motion[0, 0], 7.5)
        self.assertIn("\n7.5 2 3 0 0 0 0 0 0\n", b.to_string())
        del b  # the array keeps the document alive
        self.assertEqual(m[0, 0], 7.5)

    def test_errors_are_python_exceptions_with_their_location(self):
        broken = TWO_JOINTS.replace("OFFSET 0 10 0", "OFFSET 0 10")
        with self.assertRaises(mocap.ParseError) as e:
            mocap.parse_bvh(broken, "broken.bvh")
        self.assertEqual((e.exception.source, e.exception.line), ("broken.bvh", 8))
        self.assertGreater(e.exception.column, 1)
        self.assertIsInstance(e.exception, ValueError)
        self.assertIsInstance(e.exception, mocap.Error)
        self.assertTrue(str(e.exception).startswith("broken.bvh:8:"))
        with self.assertRaises(OSError):
            mocap.read_bvh(self.path("missing.bvh"))
        with self.assertRaises(mocap.UsageError):
            mocap.features(mocap.parse_bvh(TWO_JOINTS), layout="nope")

    def test_round_trip_through_arrays_is_byte_identical(self):
        src = bandai("dataset-2_walk_normal_001.bvh")
        a = self.path("a.bvh")
        run("convert", src, a, "-q")  # the writer's form of the file
        b = mocap.read_bvh(a)
        again = mocap.Bvh(b.joint_names, b.parents, b.offsets, b.channels, b.motion.copy(),
                          b.frame_time, b.end_sites)
        again.write(self.path("b.bvh"))
        with open(a, "rb") as x, open(self.path("b.bvh"), "rb") as y:
            self.assertEqual(x.read(), y.read())

    def test_positions_equal_the_cli(self):
        src = bandai("dataset-2_raise-up-both-hands_elderly_001.bvh")
        run("positions", src, "-o", self.path("p.npy"))
        cli = np.load(self.path("p.npy"))
        mine = mocap.read_bvh(src).positions()
        self.assertEqual(mine.shape, cli.shape)
        np.testing.assert_allclose(mine, cli, rtol=1e-6, atol=1e-4)  # float32 of cm


class Pipeline(Tmp):
    def test_features_and_windows_equal_the_windows_command(self):
        src = bandai("dataset-2_walk_normal_002.bvh")
        os.mkdir(self.path("one"))
        shutil.copy(src, self.path("one"))
        run("windows", self.path("one"), "-o", self.path("w"), "--window", "60", "--stride",
            "10", "--fps", "30", "--split", "100/0/0", "-q")
        cli = np.load(self.path("w/train/windows.npy"))
        f = mocap.features(mocap.read_bvh(src), "positions70", 30)
        self.assertEqual(f.shape[1], 70)
        np.testing.assert_array_equal(mocap.windows(f, 60, 10), cli)

    def test_a_window_ending_the_clip_equals_the_windows_command(self):
        src = bandai("dataset-2_walk_normal_002.bvh")
        os.mkdir(self.path("one"))
        shutil.copy(src, self.path("one"))
        summary = json.loads(run("windows", self.path("one"), "-o", self.path("w"), "--window",
                                 "60", "--stride", "10", "--fps", "30", "--split", "100/0/0",
                                 "--end-window", "--json"))
        self.assertEqual(summary["end_windows"], 1)
        cli = np.load(self.path("w/train/windows.npy"))
        f = mocap.features(mocap.read_bvh(src), "positions70", 30)
        plain = mocap.windows(f, 60, 10)
        self.assertNotEqual((f.shape[0] - 60) % 10, 0)  # the stride stops short of the end
        mine = mocap.windows(f, 60, 10, end_window=True)
        self.assertEqual(mine.shape[0], plain.shape[0] + 1)
        np.testing.assert_array_equal(mine[:-1], plain)
        np.testing.assert_array_equal(mine[-1], f[-60:])
        np.testing.assert_array_equal(mine, cli)
        with open(self.path("w/manifest.json")) as fh:
            self.assertTrue(json.load(fh)["end_window"])

    def test_a_short_clip_padded_equals_the_windows_command(self):
        src = bandai("dataset-2_raise-up-left-hand_active_001.bvh")  # 40-odd frames at 30 fps
        os.mkdir(self.path("one"))
        shutil.copy(src, self.path("one"))
        run("windows", self.path("one"), "-o", self.path("w"), "--window", "60", "--stride",
            "10", "--fps", "30", "--split", "100/0/0", "--pad-short", "-q")
        cli = np.load(self.path("w/train/windows.npy"))
        f = mocap.features(mocap.read_bvh(src), "positions70", 30)
        self.assertTrue(30 <= f.shape[0] < 60)
        self.assertEqual(mocap.windows(f, 60, 10).shape[0], 0)
        mine = mocap.windows(f, 60, 10, pad_short=True)
        self.assertEqual(mine.shape, (1, 60, 70))
        np.testing.assert_array_equal(mine, cli)
        np.testing.assert_array_equal(mine[0, f.shape[0]:], np.repeat(f[-1:], 60 - f.shape[0], 0))

    def test_retarget_and_gltf_equal_the_cli_byte_for_byte(self):
        src = bandai("dataset-2_walk_normal_001.bvh")
        run("retarget", src, self.path("r.bvh"), "-q")
        r = mocap.retarget(mocap.read_bvh(src))
        self.assertEqual(r.joint_names[0], "Hips")  # mocap21's root
        with open(self.path("r.bvh")) as f:
            self.assertEqual(r.to_string(), f.read())
        # Onto another skeleton (retarget --to): a CMU rig of the corpus.
        if CORPUS and os.path.exists(os.path.join(CORPUS, "assimp", "01_01.bvh")):
            rig = os.path.join(CORPUS, "assimp", "01_01.bvh")
            run("retarget", src, self.path("cmu.bvh"), "--to", rig, "-q")
            on = mocap.retarget(mocap.read_bvh(src), to=mocap.read_bvh(rig))
            self.assertEqual(on.joint_names, mocap.read_bvh(rig).joint_names)
            with open(self.path("cmu.bvh")) as f:
                self.assertEqual(on.to_string(), f.read())
        run("convert", src, self.path("cli.glb"), "-q")
        units = mocap.export_gltf([mocap.read_bvh(src)], self.path("py.glb"),
                                  names=["dataset-2_walk_normal_001"])
        self.assertAlmostEqual(units, 0.01)
        with open(self.path("cli.glb"), "rb") as x, open(self.path("py.glb"), "rb") as y:
            self.assertEqual(x.read(), y.read())

    def test_glb_clips_in_and_onto_a_character_equal_the_cli(self):
        src = bandai("dataset-2_walk_normal_001.bvh")
        run("convert", src, self.path("walk.glb"), "-q")
        # A .glb clip reads back as its BVH: the same world positions (metres here, cm there).
        back = mocap.read_motion(self.path("walk.glb"))
        self.assertEqual(back.num_frames, mocap.read_bvh(src).num_frames)
        a = mocap.read_bvh(src).positions() * 0.01
        b = back.positions()
        names = back.joint_names
        for j, name in enumerate(mocap.read_bvh(src).joint_names):
            self.assertLess(float(np.abs(a[:, j] - b[:, names.index(name)]).max()), 1e-4)
        # Onto the project's own figure: the file `mocap convert --onto` writes, byte for byte.
        run("retarget", src, self.path("c.bvh"), "-q")
        run("convert", self.path("c.bvh"), self.path("hero.glb"), "-q")
        run("convert", src, "--onto", self.path("hero.glb"), "-o", self.path("cli.glb"), "-q")
        reports = mocap.onto([mocap.read_bvh(src)], self.path("hero.glb"), self.path("py.glb"),
                             names=["dataset-2_walk_normal_001"])
        self.assertEqual(reports[0]["animation"], "dataset-2_walk_normal_001")
        self.assertEqual(reports[0]["map"], "mocap21")
        with open(self.path("cli.glb"), "rb") as x, open(self.path("py.glb"), "rb") as y:
            self.assertEqual(x.read(), y.read())

    def test_euler70_features_and_their_decode(self):
        src = bandai("dataset-2_walk_normal_001.bvh")
        f = mocap.features(mocap.read_bvh(src), "euler70", 30)
        self.assertEqual(f.shape, (mocap.read_bvh(src).num_frames, 70))
        d = mocap.decode(f, "euler70", 30)
        self.assertEqual(d.joint_names[0], "Hips")
        self.assertEqual(len([n for n, e in zip(d.joint_names, d.end_sites) if not e]), 23)

    def test_decode_gives_the_canonical_skeleton(self):
        src = bandai("dataset-2_walk_normal_001.bvh")
        d = mocap.decode(mocap.features(mocap.read_bvh(src)))
        self.assertEqual(d.joint_names[:2], ["Hips", "Spine"])
        self.assertEqual(d.num_frames, mocap.read_bvh(src).num_frames)

    def test_view_page(self):
        three = THREE or os.path.join(os.path.dirname(__file__), "../../tools/node_modules/three")
        if not os.path.exists(os.path.join(three, "build/three.module.min.js")):
            self.skipTest("three.js not installed in tools/ (scripts/deps.sh)")
        with open(self.path("two.bvh"), "w") as f:
            f.write(TWO_JOINTS)
        mocap.view([self.path("two.bvh")], self.path("v.html"), ["two"], "a title")
        with open(self.path("v.html")) as f:
            page = f.read()
        self.assertIn("<title>a title</title>", page)
        self.assertIn('"label":"two"', page)


@unittest.skipUnless(getattr(mocap, "has_models", False), "module built without LibTorch")
class Models(Tmp):
    @classmethod
    def setUpClass(cls):
        # A tiny adain run on the project's own synthetic samples, a few steps, one thread.
        cls.work = tempfile.mkdtemp(prefix="mocap-py-run-")
        w = os.path.join(cls.work, "w")
        run("synth", "-o", os.path.join(cls.work, "s"), "--takes", "2", "--length", "40", "-q")
        run("windows", os.path.join(cls.work, "s"), "-o", w, "--window", "16", "--stride", "8",
            "-q")
        cls.run_dir = os.path.join(cls.work, "adain")
        run("train", "--model", "adain", "--data", w, "-o", cls.run_dir, "--max-steps", "6",
            "--batch", "16", "--hidden", "16", "--threads", "1", "--seed", "1", "-q")
        cls.clf_dir = os.path.join(cls.work, "clf")
        run("train", "--model", "classifier", "--target", "style", "--data", w, "-o",
            cls.clf_dir, "--max-steps", "6", "--batch", "16", "--threads", "1", "-q")
        cls.clips = sorted(glob.glob(os.path.join(cls.work, "s", "*.bvh")))
        cls.windows = np.load(os.path.join(w, "train", "windows.npy"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work, ignore_errors=True)

    def test_transfer_equals_the_cli_byte_for_byte(self):
        r = mocap.load_run(self.run_dir)
        self.assertEqual((r.kind, r.layout, r.window, r.dims), ("adain", "positions70", 16, 70))
        content, style = self.clips[0], self.clips[-1]
        out = self.path("cli.bvh")
        run("transfer", self.run_dir, "--content", content, "--style", style, "-o", out, "-q")
        with open(out) as f:
            self.assertEqual(r.transfer(content, style).to_string(), f.read())
        # From a Bvh object too, and as features equal to the CLI's .npy output.
        with open(out) as f:
            self.assertEqual(r.transfer(mocap.read_bvh(content), style).to_string(), f.read())
        run("transfer", self.run_dir, "--content", content, "--style", style, "-o",
            self.path("canonical.bvh"), "--rig", "canonical", "-q")
        with open(self.path("canonical.bvh")) as f:
            self.assertEqual(r.transfer(content, style, rig="canonical").to_string(), f.read())
        run("transfer", self.run_dir, "--content", content, "--style", style, "-o",
            self.path("cli.npy"), "-q")
        np.testing.assert_array_equal(r.transfer_features(content, style),
                                      np.load(self.path("cli.npy")))
        # The cells' posture: the same as `mocap transfer --posture`, or refused by both alike.
        args = [MOCAP, "transfer", self.run_dir, "--content", content, "--style", style, "-o",
                self.path("posture.bvh"), "--posture", "-q"]
        done = subprocess.run(args, capture_output=True, text=True)
        if done.returncode == 0:
            with open(self.path("posture.bvh")) as f:
                self.assertEqual(r.transfer(content, style, posture=True).to_string(), f.read())
        else:
            self.assertIn("--posture needs", done.stderr)
            with self.assertRaises(mocap.UsageError):
                r.transfer(content, style, posture=True)
        # The style's tempo: the same as `mocap transfer --tempo`, or refused by both alike.
        args = [MOCAP, "transfer", self.run_dir, "--content", content, "--style", style, "-o",
                self.path("tempo.bvh"), "--tempo", "--json", "-q"]
        done = subprocess.run(args, capture_output=True, text=True)
        if done.returncode == 0:
            report = json.loads(done.stdout[done.stdout.index("{"):])
            with open(self.path("tempo.bvh")) as f:
                written = f.read()
            self.assertEqual(r.transfer(content, style, tempo=True).to_string(), written)
            self.assertLessEqual(report["tempo"], 1.0)
            self.assertEqual(mocap.parse_bvh(written).num_frames, report["frames"])
        else:
            self.assertIn("--tempo needs", done.stderr)
            with self.assertRaises(mocap.UsageError):
                r.transfer(content, style, tempo=True)

    def test_classify_and_generate(self):
        c = mocap.load_run(self.clf_dir)
        labels, probs = c.classify(self.windows[:7])
        self.assertEqual(labels.shape, (7,))
        self.assertEqual(probs.shape, (7, len(c.style_names)))
        np.testing.assert_allclose(probs.sum(axis=1), 1, rtol=1e-5)
        np.testing.assert_array_equal(labels, probs.argmax(axis=1))
        with self.assertRaises(mocap.UsageError):  # adain transfers; it does not generate
            mocap.load_run(self.run_dir).generate(2)

    def test_windows_in_batches(self):
        r = mocap.load_run(self.run_dir)
        w = self.windows[:5]
        rec = r.reconstruct(w)
        self.assertEqual(rec.shape, w.shape)
        self.assertEqual(rec.dtype, np.float32)
        by_name = r.transfer_windows(w, r.style_names[0])
        by_clip = r.transfer_windows(w, self.windows[5:9])
        self.assertEqual(by_name.shape, w.shape)
        self.assertEqual(by_clip.shape, w.shape)
        with self.assertRaises(mocap.UsageError):
            r.reconstruct(w[:, :8])
        with self.assertRaises(mocap.UsageError):
            r.transfer_windows(w, "no-such-style")


if __name__ == "__main__":
    unittest.main()
