// The `mocap` Python module (pybind11): BVH as NumPy arrays, FK, retargeting, features,
// windows, glTF export, the viewer page and, when built with LibTorch, the models. Every
// libmocap error comes through as a Python exception of the same kind, with the file, line and
// column of a parse error as attributes. Stubs: apps/python/mocap.pyi; a tour:
// samples/python_tour.py.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/character.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/fk.h"
#include "mocap/gltf.h"
#include "mocap/io.h"
#include "mocap/retarget.h"
#include "mocap/scene.h"
#include "mocap/viewer.h"
#include "mocap/windows.h"
#ifdef MOCAP_PY_WITH_STYLE
#include "style/model.h"
#endif

namespace py = pybind11;

namespace {

using Doc = std::shared_ptr<mocap::BvhDocument>;
using F32 = py::array_t<float, py::array::c_style | py::array::forcecast>;
using F64 = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<float> Float32(const float* data, std::vector<py::ssize_t> shape) {
  py::array_t<float> a(shape);
  std::memcpy(a.mutable_data(), data, static_cast<std::size_t>(a.size()) * sizeof(float));
  return a;
}

std::vector<std::string> ChannelNames(const mocap::BvhJoint& j) {
  std::vector<std::string> out;
  for (auto c : j.channels) out.emplace_back(mocap::ChannelName(c));
  return out;
}

mocap::Channel ParseChannel(const std::string& name) {
  for (auto c : {mocap::Channel::Xposition, mocap::Channel::Yposition, mocap::Channel::Zposition,
                 mocap::Channel::Xrotation, mocap::Channel::Yrotation, mocap::Channel::Zrotation})
    if (mocap::ChannelName(c) == name) return c;
  throw mocap::UsageError("unknown channel '" + name +
                          "' (Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation)");
}

// A document from arrays (the inverse of the Bvh attributes).
Doc FromArrays(const std::vector<std::string>& names, const std::vector<int>& parents,
               const F64& offsets, const std::vector<std::vector<std::string>>& channels,
               const F64& motion, double frame_time, std::optional<std::vector<bool>> end_sites) {
  const std::size_t n = names.size();
  if (parents.size() != n || channels.size() != n)
    throw mocap::UsageError("Bvh: names, parents and channels must have one entry per joint");
  if (offsets.ndim() != 2 || offsets.shape(0) != static_cast<py::ssize_t>(n) ||
      offsets.shape(1) != 3)
    throw mocap::UsageError("Bvh: offsets must be joints x 3");
  if (end_sites && end_sites->size() != n)
    throw mocap::UsageError("Bvh: end_sites must have one entry per joint");
  auto doc = std::make_shared<mocap::BvhDocument>();
  int first = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mocap::BvhJoint j;
    j.name = names[i];
    j.parent = parents[i];
    if (j.parent >= static_cast<int>(i) || j.parent < -1)
      throw mocap::UsageError("Bvh: joint " + std::to_string(i) +
                              "'s parent must come before it (or be -1)");
    j.offset = Eigen::Vector3d(offsets.at(i, 0), offsets.at(i, 1), offsets.at(i, 2));
    for (const auto& c : channels[i]) j.channels.push_back(ParseChannel(c));
    j.is_end_site = end_sites ? (*end_sites)[i] : false;
    j.first_channel = first;
    first += static_cast<int>(j.channels.size());
    doc->joints.push_back(std::move(j));
  }
  if (motion.ndim() != 2 || motion.shape(1) != first)
    throw mocap::UsageError("Bvh: motion must be frames x " + std::to_string(first) +
                            " (the channels' count)");
  doc->num_channels = first;
  doc->num_frames = static_cast<int>(motion.shape(0));
  doc->frame_time = frame_time;
  doc->values.assign(motion.data(), motion.data() + motion.size());
  return doc;
}

std::pair<mocap::Skeleton, mocap::Motion> Model(const mocap::BvhDocument& doc) {
  std::pair<mocap::Skeleton, mocap::Motion> sm;
  mocap::ToSkeletonMotion(doc, &sm.first, &sm.second);
  return sm;
}

py::array_t<float> Positions(const mocap::BvhDocument& doc) {
  const auto [sk, m] = Model(doc);
  const mocap::WorldPose pose = mocap::ForwardKinematics(sk, m);
  py::array_t<float> out({static_cast<py::ssize_t>(pose.num_frames),
                          static_cast<py::ssize_t>(pose.num_joints), py::ssize_t{3}});
  float* p = out.mutable_data();
  for (const auto& v : pose.positions)
    for (int k = 0; k < 3; ++k) *p++ = static_cast<float>(v[k]);
  return out;
}

mocap::Layout ParseLayout(const std::string& name) { return mocap::ParseLayout(name); }

mocap::FeatureClip Features(const mocap::BvhDocument& doc, const std::string& layout, double fps) {
  mocap::PipelineOptions po;
  po.features.layout = ParseLayout(layout);
  po.fps = fps;
  return mocap::DocumentToFeatures(doc, po);
}

mocap::BvhDocument ReadForMotion(const std::string& path) {
  mocap::BvhReadOptions ro;
  ro.require_frames = true;
  return mocap::ReadBvhFile(path, ro);
}

#ifdef MOCAP_PY_WITH_STYLE
// Windows (N x T x D) as the flat vector the models take, checked against the run.
std::vector<float> Windows(const F32& w, const style::ModelInfo& info) {
  if (w.ndim() != 3 || w.shape(1) != info.window || w.shape(2) != info.dims)
    throw mocap::UsageError("windows must be n x " + std::to_string(info.window) + " x " +
                            std::to_string(info.dims) + " for this run");
  return std::vector<float>(w.data(), w.data() + w.size());
}

py::array_t<float> AsWindows(const std::vector<float>& v, const style::ModelInfo& info) {
  const py::ssize_t per = static_cast<py::ssize_t>(info.window) * info.dims;
  return Float32(v.data(), {static_cast<py::ssize_t>(v.size()) / per, info.window, info.dims});
}

// A clip as the run's features: a path or a Bvh (retargeted, resampled to the run's rate) or a
// frames x D array.
// `canonical` (may be null): for a BVH clip, the motion on the layout's canonical skeleton its
// features were taken from (a transfer's bones take its twist, FeatureOptions::twist_reference).
mocap::FeatureClip ClipOf(const py::object& clip, const style::ModelInfo& info,
                          mocap::Motion* canonical = nullptr) {
  mocap::FeatureClip fc;
  if (py::isinstance<py::array>(clip)) {
    const F32 a = clip.cast<F32>();
    if (a.ndim() != 2 || a.shape(1) != info.dims)
      throw mocap::UsageError("a clip array must be frames x " + std::to_string(info.dims));
    fc.layout = info.layout;
    fc.fps = info.fps;
    fc.frames = Eigen::Map<const mocap::FeatureMatrix>(a.data(), a.shape(0), a.shape(1));
    return fc;
  }
  const mocap::BvhDocument doc =
      py::isinstance<py::str>(clip) ? ReadForMotion(clip.cast<std::string>()) : *clip.cast<Doc>();
  mocap::PipelineOptions po;
  po.features.layout = info.layout;
  po.fps = info.fps;
  return mocap::DocumentToFeatures(doc, po, nullptr, canonical);
}

std::vector<float> Values(const mocap::FeatureClip& c) {
  return std::vector<float>(c.frames.data(), c.frames.data() + c.frames.size());
}

// The transfer `mocap transfer` runs: the content clip's features with the model's frames.
// tempo: the style's tempo (`mocap transfer --tempo`): the content clip retimed first, a BVH
// through its document, which `retimed` (may be null) then holds for the joints a rig keeps.
mocap::FeatureClip Transfer(const style::Model& r, const py::object& content,
                            const py::object& style, std::optional<double> strength,
                            std::optional<bool> residual, int hop, bool stance_root, bool posture,
                            std::optional<bool> tempo_given, mocap::Motion* canonical = nullptr,
                            std::optional<mocap::BvhDocument>* retimed = nullptr,
                            mocap::FeatureMatrix* residual_of = nullptr) {
  const auto& info = r.info();
  mocap::FeatureClip c = ClipOf(content, info, canonical);
  mocap::FeatureClip s;
  int style_index = -1;
  if (py::isinstance<py::str>(style) &&
      !std::filesystem::is_regular_file(style.cast<std::string>()))
    style_index = r.StyleIndex(style.cast<std::string>());
  else
    s = ClipOf(style, info);
  auto to = style::ClipTransferOptions::FromRun(info);
  to.hop = hop > 0 ? hop : std::max(1, info.window / 2);
  if (strength) to.strength = *strength;
  if (residual) to.residual = *residual;
  to.posture = posture;
  to.stance_root = stance_root;
  if (tempo_given) to.tempo = *tempo_given;
  if (to.tempo) {
    if (!info.tempo_ready)
      throw mocap::UsageError(
          "tempo=True needs a positions70 run with activity and style heads that holds its "
          "cells' clip lengths (`mocap tune RUN --data W`)");
    const double k = style::TempoFactor(r, Values(c), c.num_frames(), Values(s), s.num_frames(),
                                        style_index, to.hop);
    if (k != 1.0) {
      if (py::isinstance<py::array>(content)) {
        int n = 0;
        const auto v = mocap::RetimePositions70(Values(c), c.num_frames(), k, &n);
        c.frames = Eigen::Map<const mocap::FeatureMatrix>(v.data(), n, info.dims);
      } else {
        const mocap::BvhDocument doc = py::isinstance<py::str>(content)
                                           ? ReadForMotion(content.cast<std::string>())
                                           : *content.cast<Doc>();
        mocap::BvhDocument again = mocap::RetimeDocument(doc, k);
        mocap::PipelineOptions po;
        po.features.layout = info.layout;
        po.fps = info.fps;
        c = mocap::DocumentToFeatures(again, po, nullptr, canonical);
        if (retimed) *retimed = std::move(again);
      }
    }
  }
  py::gil_scoped_release release;
  const auto out =
      style::TransferClip(r, Values(c), c.num_frames(), Values(s), s.num_frames(), style_index, to);
  // A residual result's pins keep the content clip's own foot drift, as `mocap transfer`'s do.
  if (residual_of && to.residual && info.layout == mocap::Layout::Positions70)
    *residual_of = c.frames;
  mocap::FeatureClip t = c;  // its root path and start; the run's layout and rate
  t.layout = info.layout;
  t.fps = info.fps;
  t.frames = Eigen::Map<const mocap::FeatureMatrix>(out.data(), c.num_frames(), info.dims);
  return t;
}
#endif

}  // namespace

PYBIND11_MODULE(mocap, m) {
  m.doc() =
      "mocap: motion capture for style transfer. BVH as NumPy arrays, forward kinematics, "
      "retargeting onto the canonical skeleton, 70-number features and windows, glTF export, "
      "a browser viewer page, and trained models (load a run, transfer, classify, generate).";

  // Each error is a mocap.Error and the built-in exception a Python caller would catch.
  auto make = [&m](const char* name, std::vector<PyObject*> bases, const char* doc) {
    py::tuple t(bases.size());
    for (std::size_t i = 0; i < bases.size(); ++i)
      t[i] = py::reinterpret_borrow<py::object>(bases[i]);
    const std::string full = std::string("mocap.") + name;
    py::object type = py::reinterpret_steal<py::object>(
        PyErr_NewExceptionWithDoc(full.c_str(), doc, t.ptr(), nullptr));
    m.attr(name) = type;
    return type;
  };
  // Leaked on purpose: they live as long as the interpreter, and must not be released after it.
  static py::handle error =
      make("Error", {PyExc_RuntimeError}, "Base of every mocap error.").release();
  static py::handle io_error =
      make("IoError", {error.ptr(), PyExc_OSError}, "A file could not be opened, read or written.")
          .release();
  static py::handle usage_error =
      make("UsageError", {error.ptr(), PyExc_ValueError}, "Invalid arguments or options.")
          .release();
  static py::handle parse_error =
      make("ParseError", {error.ptr(), PyExc_ValueError},
           "Input that does not follow its format; .source, .line and .column say where.")
          .release();
  static py::handle skeleton_error =
      make("SkeletonError", {error.ptr()}, "A skeleton a stage cannot use; .joint names its index.")
          .release();
  py::register_exception_translator([](std::exception_ptr p) {
    auto raise = [](py::handle type, const std::exception& e,
                    const std::vector<std::pair<const char*, py::object>>& attrs) {
      py::object ex = type(e.what());
      for (const auto& [k, v] : attrs) ex.attr(k) = v;
      PyErr_SetObject(type.ptr(), ex.ptr());
    };
    try {
      if (p) std::rethrow_exception(p);
    } catch (const mocap::ParseError& e) {
      raise(parse_error, e,
            {{"source", py::str(e.source())},
             {"line", py::int_(e.line())},
             {"column", py::int_(e.column())},
             {"message", py::str(e.message())}});
    } catch (const mocap::IoError& e) {
      raise(io_error, e, {});
    } catch (const mocap::UsageError& e) {
      raise(usage_error, e, {});
    } catch (const mocap::SkeletonError& e) {
      raise(skeleton_error, e, {{"joint", py::int_(e.joint())}});
    } catch (const mocap::Error& e) {
      raise(error, e, {});
    }
  });

  py::class_<mocap::BvhDocument, Doc>(m, "Bvh",
                                      "A BVH file: its hierarchy and its motion as arrays.")
      .def(py::init(&FromArrays), py::arg("joint_names"), py::arg("parents"), py::arg("offsets"),
           py::arg("channels"), py::arg("motion"), py::arg("frame_time"),
           py::arg("end_sites") = py::none(),
           "A document from arrays: names, parent indices (-1 for a root, parents first), "
           "offsets (joints x 3), channel names per joint, motion (frames x channels, degrees "
           "and file units), frame time in seconds, and which joints are End Sites.")
      .def_property_readonly(
          "joint_names",
          [](const mocap::BvhDocument& d) {
            std::vector<std::string> v;
            for (const auto& j : d.joints) v.push_back(j.name);
            return v;
          },
          "joint names in file order (End Sites: '<parent>_end')")
      .def_property_readonly(
          "parents",
          [](const mocap::BvhDocument& d) {
            py::array_t<int> a(static_cast<py::ssize_t>(d.joints.size()));
            for (std::size_t i = 0; i < d.joints.size(); ++i) a.mutable_at(i) = d.joints[i].parent;
            return a;
          },
          "parent index of each joint (-1 for a root), int32")
      .def_property_readonly(
          "offsets",
          [](const mocap::BvhDocument& d) {
            py::array_t<double> a({static_cast<py::ssize_t>(d.joints.size()), py::ssize_t{3}});
            for (std::size_t i = 0; i < d.joints.size(); ++i)
              for (int k = 0; k < 3; ++k) a.mutable_at(i, k) = d.joints[i].offset[k];
            return a;
          },
          "OFFSET of each joint (joints x 3, file units, float64; a copy)")
      .def_property_readonly(
          "channels",
          [](const mocap::BvhDocument& d) {
            std::vector<std::vector<std::string>> v;
            for (const auto& j : d.joints) v.push_back(ChannelNames(j));
            return v;
          },
          "channel names of each joint, in file order")
      .def_property_readonly(
          "end_sites",
          [](const mocap::BvhDocument& d) {
            std::vector<bool> v;
            for (const auto& j : d.joints) v.push_back(j.is_end_site);
            return v;
          },
          "whether each joint is an End Site")
      .def_property_readonly(
          "motion",
          [](py::object self) {
            auto& d = self.cast<mocap::BvhDocument&>();
            return py::array_t<double>(
                {static_cast<py::ssize_t>(d.num_frames), static_cast<py::ssize_t>(d.num_channels)},
                d.values.data(), self);
          },
          "the motion, frames x channels (degrees and file units), float64: a view of the "
          "document's own values (no copy); writing to it edits the document")
      .def_readwrite("frame_time", &mocap::BvhDocument::frame_time, "seconds per frame")
      .def_property_readonly("fps", [](const mocap::BvhDocument& d) { return 1.0 / d.frame_time; })
      .def_readonly("num_frames", &mocap::BvhDocument::num_frames)
      .def_readonly("num_channels", &mocap::BvhDocument::num_channels)
      .def("positions", &Positions,
           "world position of every joint (End Sites too), frames x joints x 3, file units, "
           "float32; the same as `mocap positions`")
      .def(
          "to_string",
          [](const mocap::BvhDocument& d, int precision) {
            mocap::BvhWriteOptions o;
            o.precision = precision;
            return mocap::WriteBvhString(d, o);
          },
          py::arg("precision") = 0,
          "the BVH text (precision 0: the shortest text that reads back exactly)")
      .def(
          "write",
          [](const mocap::BvhDocument& d, const std::string& path, int precision) {
            mocap::BvhWriteOptions o;
            o.precision = precision;
            mocap::WriteBvhFile(d, path, o);
          },
          py::arg("path"), py::arg("precision") = 0,
          "write the BVH file atomically (as `mocap convert` writes it)")
      .def("__repr__", [](const mocap::BvhDocument& d) {
        return "<mocap.Bvh " + std::to_string(d.joints.size()) + " joints, " +
               std::to_string(d.num_frames) + " frames at " +
               std::to_string(static_cast<int>(1.0 / d.frame_time + 0.5)) + " fps>";
      });

  m.def(
      "read_bvh",
      [](const std::string& path, bool require_frames) {
        mocap::BvhReadOptions ro;
        ro.require_frames = require_frames;
        py::gil_scoped_release release;
        return std::make_shared<mocap::BvhDocument>(mocap::ReadBvhFile(path, ro));
      },
      py::arg("path"), py::arg("require_frames") = false,
      "read a BVH file; a ParseError says where it stopped (source, line, column)");
  m.def(
      "read_motion",
      [](const std::string& path, const std::string& animation, double fps) {
        py::gil_scoped_release release;
        if (!mocap::IsSceneFile(path))
          return std::make_shared<mocap::BvhDocument>(mocap::ReadBvhFile(path));
        mocap::SceneImportOptions so;
        so.animation = animation;
        so.fps = fps;
        return std::make_shared<mocap::BvhDocument>(mocap::ImportScene(path, so));
      },
      py::arg("path"), py::arg("animation") = "", py::arg("fps") = 0.0,
      "read any clip: BVH, or FBX, glTF (.gltf/.glb) and COLLADA (.dae) through assimp into "
      "the same Bvh form (mocap/scene.h); animation: its name or index (default the first; a "
      "path ending in #NAME or #INDEX says the same, as in every mocap command); "
      "fps: the rate to sample at (0: from the keys)");
  m.def(
      "onto",
      [](const std::vector<Doc>& clips, const std::string& character, const std::string& path,
         const std::string& character_map, const std::string& map, std::vector<std::string> names) {
        if (clips.empty()) throw mocap::UsageError("onto: no clips");
        mocap::CharacterOptions co;
        if (!character_map.empty()) co.map = mocap::LoadJointMap(character_map);
        mocap::RetargetOptions ro;
        if (!map.empty()) ro.map = mocap::LoadJointMap(map);
        std::vector<mocap::CharacterReport> reports;
        {
          py::gil_scoped_release release;
          const auto ch = mocap::GltfCharacter::Read(character, co);
          std::vector<mocap::GltfClip> out;
          for (std::size_t i = 0; i < clips.size(); ++i) {
            const auto [sk, motion] = Model(*clips[i]);
            out.push_back({i < names.size() ? names[i] : "clip" + std::to_string(i + 1),
                           mocap::Retarget(sk, motion, ro)});
          }
          ch.AnimateToFile(out, path, &reports);
        }
        py::list result;
        for (const auto& r : reports) {
          py::dict d;
          d["animation"] = r.animation;
          d["index"] = r.animation_index;
          d["frames"] = r.frames;
          d["map"] = r.preset;
          d["root_carrier"] = r.root_carrier;
          d["root_scale"] = r.root_scale;
          d["driven"] = r.driven;
          d["kept"] = r.kept;
          d["reparented"] = r.reparented;
          d["foot_off_ground_mean"] = r.foot_lift_mean;
          d["foot_off_ground_worst"] = r.foot_lift_worst;
          result.append(d);
        }
        return result;
      },
      py::arg("clips"), py::arg("character"), py::arg("path"), py::arg("character_map") = "",
      py::arg("map") = "", py::arg("names") = std::vector<std::string>{},
      "write a skinned glTF character (.glb) with each Bvh clip as a new animation, as `mocap "
      "convert CLIP --onto CHARACTER -o PATH` (character_map: its --onto-map file; map: the "
      "clips' --map); returns one report (a dict) per clip");
  m.def(
      "parse_bvh",
      [](const std::string& text, const std::string& name) {
        return std::make_shared<mocap::BvhDocument>(mocap::ReadBvhString(text, name));
      },
      py::arg("text"), py::arg("name") = "<string>", "read BVH text");
  m.def(
      "retarget",
      [](const mocap::BvhDocument& doc, const std::string& target, const std::string& order,
         const std::string& map, const Doc& to, const std::string& to_map) {
        mocap::RetargetOptions ro;
        ro.target = mocap::ParseRetargetTarget(target);
        if (!map.empty()) ro.map = mocap::LoadJointMap(map);
        const auto [sk, motion] = Model(doc);
        const mocap::Motion out = mocap::Retarget(sk, motion, ro);
        if (to) {  // as `mocap retarget --to`
          if (ro.target != mocap::RetargetTarget::Mocap21)
            throw mocap::UsageError("retarget: to= goes through mocap21");
          const auto rig = Model(*to);
          mocap::JointMap rig_map;
          if (!to_map.empty()) rig_map = mocap::LoadJointMap(to_map);
          if (rig_map.source.empty() && mocap::SameSkeleton(sk, rig.first)) rig_map = ro.map;
          return std::make_shared<mocap::BvhDocument>(mocap::ResultOnRig(out, *to, &doc, rig_map));
        }
        mocap::BvhChannelLayout layout;
        layout.rotation_order = mocap::EulerOrder::Parse(order);
        return std::make_shared<mocap::BvhDocument>(
            mocap::FromSkeletonMotion(mocap::TargetSkeleton(ro.target), out, layout));
      },
      py::arg("bvh"), py::arg("target") = "mocap21", py::arg("order") = "ZXY", py::arg("map") = "",
      py::arg("to") = py::none(), py::arg("to_map") = "",
      "the clip on the canonical skeleton (mocap21 or mvn23, metres, Y up), as `mocap "
      "retarget` writes it; map: a --map JSON file; to: a Bvh whose skeleton it goes onto "
      "instead (`retarget --to`), to_map: that skeleton's map file");
  m.def(
      "features",
      [](const mocap::BvhDocument& doc, const std::string& layout, double fps) {
        const auto c = Features(doc, layout, fps);
        return Float32(c.frames.data(), {c.frames.rows(), c.frames.cols()});
      },
      py::arg("bvh"), py::arg("layout") = "positions70", py::arg("fps") = 30.0,
      "70 numbers a frame (positions70 or euler70; docs/features.md), frames x 70, float32: "
      "retargeted onto the layout's skeleton and resampled to fps (0 keeps the file's)");
  m.def(
      "decode",
      [](const F32& frames, const std::string& layout, double fps, bool pin_feet) {
        if (frames.ndim() != 2) throw mocap::UsageError("decode: frames must be frames x 70");
        mocap::FeatureClip c;
        c.layout = ParseLayout(layout);
        c.fps = fps;
        c.frames =
            Eigen::Map<const mocap::FeatureMatrix>(frames.data(), frames.shape(0), frames.shape(1));
        mocap::FeatureOptions fo;
        fo.pin_feet = pin_feet;
        return std::make_shared<mocap::BvhDocument>(mocap::FeatureClipToBvh(c, fo));
      },
      py::arg("frames"), py::arg("layout") = "positions70", py::arg("fps") = 30.0,
      py::arg("pin_feet") = true, "feature frames back to a BVH on the layout's skeleton");
  m.def(
      "windows",
      [](const F32& frames, int window, int stride, bool pad_short, bool end_window) {
        if (frames.ndim() != 2) throw mocap::UsageError("windows: frames must be frames x dims");
        mocap::WindowOptions wo;
        wo.length = window;
        wo.stride = stride;
        wo.pad_short = pad_short;
        wo.end_window = end_window;
        const int n = static_cast<int>(frames.shape(0));
        const std::vector<int> starts = mocap::WindowStarts(n, wo);
        const py::ssize_t d = frames.shape(1);
        py::array_t<float> out(
            {static_cast<py::ssize_t>(starts.size()), static_cast<py::ssize_t>(window), d});
        for (std::size_t i = 0; i < starts.size(); ++i)
          for (int t = 0; t < window; ++t)  // a padded window holds the last frame
            std::memcpy(out.mutable_data(static_cast<py::ssize_t>(i), t),
                        frames.data(std::min(starts[i] + t, n - 1)),
                        static_cast<std::size_t>(d) * sizeof(float));
        return out;
      },
      py::arg("frames"), py::arg("window") = 60, py::arg("stride") = 10,
      py::arg("pad_short") = false, py::arg("end_window") = false,
      "cut frames x dims into windows x window x dims, a window every stride frames (as `mocap "
      "windows` cuts a clip; the last frames that do not fill a window are left out). "
      "pad_short: a clip shorter than a window but at least half as long gives one window, its "
      "last frame held (as `mocap windows --pad-short`). end_window: one more window ending on "
      "the last frame where the stride stops short of it (as `mocap windows --end-window`)");
  m.def(
      "export_gltf",
      [](const std::vector<Doc>& clips, const std::string& path, double units, bool mesh,
         std::vector<std::string> names) {
        if (clips.empty()) throw mocap::UsageError("export_gltf: no clips");
        mocap::Skeleton skeleton;
        std::vector<mocap::GltfClip> out;
        for (std::size_t i = 0; i < clips.size(); ++i) {
          auto [sk, motion] = Model(*clips[i]);
          if (i == 0)
            skeleton = sk;
          else if (sk.names != skeleton.names || sk.parents != skeleton.parents)
            throw mocap::UsageError("export_gltf: clip " + std::to_string(i) +
                                    "'s hierarchy differs from the first's");
          out.push_back({i < names.size() ? names[i] : "clip" + std::to_string(i + 1), motion});
        }
        mocap::GltfOptions go;
        go.units_to_metres = units > 0 ? units : mocap::GuessUnitsToMetres(skeleton);
        go.mesh = mesh;
        mocap::ExportGltfFile(path, skeleton, out, go);
        return go.units_to_metres;
      },
      py::arg("clips"), py::arg("path"), py::arg("units") = 0.0, py::arg("mesh") = true,
      py::arg("names") = std::vector<std::string>{},
      "write Bvh clips of one skeleton as .glb or .gltf, an animation each (as `mocap convert`); "
      "units: metres per file unit (0 guesses); returns the units used");
  m.def(
      "view",
      [](const std::vector<std::string>& files, const std::string& path,
         std::vector<std::string> labels, const std::string& title) {
        std::vector<mocap::ViewClip> clips;
        for (std::size_t i = 0; i < files.size(); ++i)
          clips.push_back(mocap::ReadViewClip(
              files[i],
              i < labels.size() ? labels[i] : std::filesystem::path(files[i]).stem().string()));
        mocap::ViewerOptions vo;
        vo.title = title;
        mocap::WriteFileAtomic(path, mocap::ViewerPage(clips, vo));
      },
      py::arg("files"), py::arg("path"), py::arg("labels") = std::vector<std::string>{},
      py::arg("title") = "",
      "write an HTML page that plays .bvh/.glb/.gltf files side by side (as `mocap view`)");

#ifdef MOCAP_PY_WITH_STYLE
  m.attr("has_models") = true;
  py::class_<style::Model, std::shared_ptr<style::Model>>(
      m, "Run", "A trained run (mocap train): reconstruct, transfer, classify, generate.")
      .def_property_readonly("kind", [](const style::Model& r) { return r.info().traits.name; })
      .def_property_readonly(
          "layout",
          [](const style::Model& r) { return std::string(mocap::LayoutName(r.info().layout)); })
      .def_property_readonly("window", [](const style::Model& r) { return r.info().window; })
      .def_property_readonly("dims", [](const style::Model& r) { return r.info().dims; })
      .def_property_readonly("fps", [](const style::Model& r) { return r.info().fps; })
      .def_property_readonly("style_names",
                             [](const style::Model& r) { return r.info().style_names; })
      .def_property_readonly("content_names",
                             [](const style::Model& r) { return r.info().content_names; })
      .def(
          "reconstruct",
          [](const style::Model& r, const F32& w) {
            return AsWindows(r.Reconstruct(Windows(w, r.info())), r.info());
          },
          py::arg("windows"),
          "windows (n x T x D, in physical units as windows.npy holds them) decoded back")
      .def(
          "classify",
          [](const style::Model& r, const F32& w) {
            std::vector<float> probs;
            const auto labels = r.Classify(Windows(w, r.info()), &probs);
            const py::ssize_t n = static_cast<py::ssize_t>(labels.size());
            py::array_t<int> l(n);
            for (py::ssize_t i = 0; i < n; ++i) l.mutable_at(i) = labels[i];
            return py::make_tuple(
                l, Float32(probs.data(), {n, n > 0 ? static_cast<py::ssize_t>(probs.size()) / n
                                                   : py::ssize_t{0}}));
          },
          py::arg("windows"), "a classifier run: (labels int32, probabilities n x classes)")
      .def(
          "generate",
          [](const style::Model& r, int n, const std::string& style, std::uint64_t seed) {
            return AsWindows(r.Generate(n, style.empty() ? -1 : r.StyleIndex(style), seed),
                             r.info());
          },
          py::arg("n"), py::arg("style") = "", py::arg("seed") = 1, "n new windows")
      .def(
          "transfer",
          [](const style::Model& r, const py::object& content, const py::object& style,
             std::optional<double> strength, std::optional<bool> residual, int hop, bool pin_feet,
             bool stance_root, const py::object& rig, bool posture, std::optional<bool> tempo) {
            mocap::Motion canonical;
            std::optional<mocap::BvhDocument> retimed;
            mocap::FeatureMatrix residual_of;
            const auto t = Transfer(r, content, style, strength, residual, hop, stance_root,
                                    posture, tempo, &canonical, &retimed, &residual_of);
            mocap::FeatureOptions fo;
            fo.pin_feet = pin_feet;
            fo.pin_max_correction = mocap::kModelPinReach;
            if (residual_of.rows() > 0) fo.pin_reference = &residual_of;
            // As `mocap transfer`: the result's bones turn about themselves as the content's.
            if (r.info().layout == mocap::Layout::Positions70 &&
                canonical.num_frames == t.num_frames())
              fo.twist_reference = &canonical;
            // The skeleton it is written on, as `mocap transfer --rig`: the content clip's own
            // (features have none), "canonical", or a Bvh or path.
            const bool named =
                !py::isinstance<py::str>(rig) ||
                (rig.cast<std::string>() != "content" && rig.cast<std::string>() != "canonical");
            const bool onto = mocap::DecodesOntoAnyRig(r.info().layout) &&
                              (named || (rig.cast<std::string>() == "content" &&
                                         !py::isinstance<py::array>(content)));
            if (named && !mocap::DecodesOntoAnyRig(r.info().layout))
              throw mocap::UsageError(
                  "transfer: rig= needs a run whose features decode onto mocap21");
            if (!onto) return std::make_shared<mocap::BvhDocument>(mocap::FeatureClipToBvh(t, fo));
            const mocap::BvhDocument content_doc = retimed ? *retimed
                                                   : py::isinstance<py::str>(content)
                                                       ? ReadForMotion(content.cast<std::string>())
                                                       : *content.cast<Doc>();
            const mocap::BvhDocument rig_doc =
                !named ? content_doc
                       : (py::isinstance<py::str>(rig) ? ReadForMotion(rig.cast<std::string>())
                                                       : *rig.cast<Doc>());
            return std::make_shared<mocap::BvhDocument>(
                mocap::ResultOnRig(mocap::FeaturesToMotion(t, fo), rig_doc, &content_doc));
          },
          py::arg("content"), py::arg("style"), py::arg("strength") = py::none(),
          py::arg("residual") = py::none(), py::arg("hop") = 0, py::arg("pin_feet") = true,
          py::arg("stance_root") = true, py::arg("rig") = "content", py::arg("posture") = false,
          py::arg("tempo") = py::none(),
          "put the style of a clip (a path, a Bvh or frames x D features) or a style name on "
          "a whole content clip: the BVH `mocap transfer` writes, with the run's stored mode "
          "and strength unless given (posture=True: `mocap transfer --posture`; tempo: the "
          "run's stored choice unless True or False, `--tempo` / `--no-tempo`; with it the "
          "result can be shorter), on the content "
          "clip's own skeleton (rig='content'), "
          "mocap21 (rig='canonical') or another Bvh's (a Bvh or a path)")
      .def(
          "transfer_features",
          [](const style::Model& r, const py::object& content, const py::object& style,
             std::optional<double> strength, std::optional<bool> residual, int hop,
             bool stance_root, bool posture, std::optional<bool> tempo) {
            const auto t =
                Transfer(r, content, style, strength, residual, hop, stance_root, posture, tempo);
            return Float32(t.frames.data(), {t.frames.rows(), t.frames.cols()});
          },
          py::arg("content"), py::arg("style"), py::arg("strength") = py::none(),
          py::arg("residual") = py::none(), py::arg("hop") = 0, py::arg("stance_root") = true,
          py::arg("posture") = false, py::arg("tempo") = py::none(),
          "the same transfer as frames x D features (what `mocap transfer -o OUT.npy` writes)")
      .def(
          "transfer_windows",
          [](const style::Model& r, const F32& windows, const py::object& style) {
            const auto w = Windows(windows, r.info());
            if (py::isinstance<py::str>(style))
              return AsWindows(r.TransferToStyle(w, r.StyleIndex(style.cast<std::string>())),
                               r.info());
            const auto s = Windows(style.cast<F32>(), r.info());
            const auto codes = r.StyleCodes(s);
            const std::size_t k = static_cast<std::size_t>(r.info().options.style_code);
            const std::size_t count = k > 0 ? codes.size() / k : 0;
            if (count == 0) throw mocap::UsageError("transfer_windows: no style windows");
            std::vector<float> mean(k, 0.0f);
            for (std::size_t i = 0; i < count; ++i)
              for (std::size_t j = 0; j < k; ++j)
                mean[j] += codes[i * k + j] / static_cast<float>(count);
            return AsWindows(r.TransferToCode(w, mean), r.info());
          },
          py::arg("windows"), py::arg("style"),
          "a batch of windows (n x T x D) decoded with a style name's code, or with the mean "
          "style code of style windows (m x T x D), as a whole-clip transfer takes a style clip");
  m.def(
      "load_run",
      [](const std::string& path) {
        return std::make_shared<style::Model>(style::Model::Load(path));
      },
      py::arg("path"), "load a run folder or checkpoint");
#else
  m.attr("has_models") = false;
#endif
}
