#include "mocap/render.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "detail/text.h"
#include "mocap/canvas.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/io.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

namespace mocap {

namespace {

const Rgb kBackground{250, 250, 247};
const Rgb kLeft{40, 90, 200};
const Rgb kRight{205, 50, 45};
const Rgb kCentre{55, 55, 60};
const Rgb kContact{20, 170, 60};
const Rgb kFloor{150, 150, 150};
const Rgb kText{30, 30, 30};

enum class Side { Left, Right, Centre };

using detail::Lower;

// Side of a joint from its name: "LeftArm", "Arm_L", "l_arm", "mixamorig:LeftArm", "lHand".
Side SideOf(const std::string& name) {
  std::string n = name;
  const std::size_t colon = n.rfind(':');
  if (colon != std::string::npos) n = n.substr(colon + 1);
  const std::string low = Lower(n);
  if (low.find("left") != std::string::npos) return Side::Left;
  if (low.find("right") != std::string::npos) return Side::Right;
  auto ends = [&](const char* suf) {
    const std::size_t k = std::char_traits<char>::length(suf);
    return low.size() > k && low.compare(low.size() - k, k, suf) == 0;
  };
  auto starts = [&](const char* pre) {
    const std::size_t k = std::char_traits<char>::length(pre);
    return low.size() > k && low.compare(0, k, pre) == 0;
  };
  if (ends("_l") || ends(".l") || starts("l_") || starts("l.")) return Side::Left;
  if (ends("_r") || ends(".r") || starts("r_") || starts("r.")) return Side::Right;
  // Camel case with a one-letter prefix: "lHand", "LHand" followed by an upper-case letter.
  if (n.size() > 2 && (n[0] == 'l' || n[0] == 'L') &&
      std::isupper(static_cast<unsigned char>(n[1])))
    return Side::Left;
  if (n.size() > 2 && (n[0] == 'r' || n[0] == 'R') &&
      std::isupper(static_cast<unsigned char>(n[1])))
    return Side::Right;
  return Side::Centre;
}

// Everything needed to draw one row.
struct RowGeometry {
  WorldPose pose;
  std::vector<Side> side;
  std::vector<bool> foot_candidate;
  Eigen::Vector3d facing = Eigen::Vector3d::UnitZ();
  double height = 1.0;  // what a panel must fit: the clip's vertical extent (motion units)
  double body = 1.0;    // the standing figure's height (rest pose), for contact thresholds
  // Roots with a single child (Bandai-Namco's joint_Root on the floor): a reference point, not
  // a bone to draw.
  std::vector<bool> reference_root;
  double floor = 0.0;
  double fps = 30.0;
};

RowGeometry Analyse(const Skeleton& sk, const Motion& m) {
  RowGeometry g;
  g.pose = ForwardKinematics(sk, m);
  g.fps = m.frame_time > 0 ? 1.0 / m.frame_time : 30.0;
  const int J = sk.num_joints();
  g.side.resize(J);
  for (int j = 0; j < J; ++j) {
    g.side[j] = SideOf(sk.names[j]);
    // End Sites take their parent's side.
    if (sk.is_end_site[j] && sk.parents[j] >= 0) g.side[j] = g.side[sk.parents[j]];
  }
  g.reference_root.assign(J, false);
  for (int j = 0; j < J; ++j)
    g.reference_root[j] = sk.parents[j] < 0 && sk.Children(j).size() == 1 && J > 2;
  // Rest poses differ (T-pose, or Bandai-Namco's bones along X), so sizes come from the clip:
  // the body is the mean vertical extent of a frame, the panel fits the whole clip's extent.
  double mmin = 1e300, mmax = -1e300, extent = 0;
  const int F = g.pose.num_frames;
  std::vector<double> mean_y(static_cast<std::size_t>(J), 0.0);
  for (int f = 0; f < F; ++f) {
    double lo = 1e300, hi = -1e300;
    for (int j = 0; j < J; ++j) {
      if (g.reference_root[j]) continue;
      const double y = g.pose.position(f, j).y();
      lo = std::min(lo, y);
      hi = std::max(hi, y);
      mean_y[j] += y / F;
    }
    if (hi >= lo) extent += (hi - lo) / F;
    mmin = std::min(mmin, lo);
    mmax = std::max(mmax, hi);
  }
  g.floor = mmin < 1e299 ? mmin : 0.0;
  g.height = mmax > mmin ? mmax - mmin : 1.0;
  g.body = extent > 1e-9 ? extent : g.height;
  g.foot_candidate.resize(J);
  for (int j = 0; j < J; ++j)
    g.foot_candidate[j] = !g.reference_root[j] && mean_y[j] - g.floor < 0.15 * g.body;

  // Facing: (left - right) x up, averaged over the clip; else the travel direction; else +Z.
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  for (int f = 0; f < g.pose.num_frames; ++f) {
    Eigen::Vector3d l = Eigen::Vector3d::Zero(), r = Eigen::Vector3d::Zero();
    int nl = 0, nr = 0;
    for (int j = 0; j < J; ++j) {
      if (g.side[j] == Side::Left) l += g.pose.position(f, j), ++nl;
      if (g.side[j] == Side::Right) r += g.pose.position(f, j), ++nr;
    }
    if (nl && nr) acc += (l / nl - r / nr).cross(Eigen::Vector3d::UnitY());
  }
  acc.y() = 0;
  if (acc.norm() < 1e-9 && g.pose.num_frames > 1 && J > 0) {
    acc = g.pose.position(g.pose.num_frames - 1, 0) - g.pose.position(0, 0);
    acc.y() = 0;
  }
  if (acc.norm() > 1e-9) g.facing = acc.normalized();
  return g;
}

struct View {
  Eigen::Vector3d right;  // screen x
  Eigen::Vector3d depth;  // larger = farther from the viewer
};

void DrawPanel(Canvas& cv, const Skeleton& sk, const RowGeometry& g, int frame, const View& v,
               int px, int py, int pw, int ph, const RenderOptions& o) {
  cv.SetClip(px, py, px + pw, py + ph);
  const double scale = 0.80 * ph / g.height;
  const double base = py + ph - 0.08 * ph;  // floor line
  const int J = sk.num_joints();
  // Centre on the mean of the joints drawn (a reference root on the floor may be far away).
  double cx = 0;
  int nc = 0;
  for (int j = 0; j < J; ++j)
    if (!g.reference_root[j]) cx += g.pose.position(frame, j).dot(v.right), ++nc;
  if (nc) cx /= nc;
  auto sx = [&](const Eigen::Vector3d& p) { return px + pw * 0.5 + (p.dot(v.right) - cx) * scale; };
  auto sy = [&](const Eigen::Vector3d& p) { return base - (p.y() - g.floor) * scale; };
  cv.Line(px + 4, base + o.line_width, px + pw - 4, base + o.line_width, 1.0, kFloor);
  // Bones, far ones first and paler.
  std::vector<int> order;
  for (int j = 0; j < J; ++j)
    if (sk.parents[j] >= 0 && !g.reference_root[sk.parents[j]]) order.push_back(j);
  auto mid_depth = [&](int j) {
    return (g.pose.position(frame, j) + g.pose.position(frame, sk.parents[j])).dot(v.depth);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return mid_depth(a) > mid_depth(b); });
  double dmin = 1e300, dmax = -1e300;
  for (int j : order) {
    dmin = std::min(dmin, mid_depth(j));
    dmax = std::max(dmax, mid_depth(j));
  }
  for (int j : order) {
    const Eigen::Vector3d& a = g.pose.position(frame, sk.parents[j]);
    const Eigen::Vector3d& b = g.pose.position(frame, j);
    const Side s = g.side[j] != Side::Centre ? g.side[j] : g.side[sk.parents[j]];
    Rgb c = s == Side::Left ? kLeft : s == Side::Right ? kRight : kCentre;
    const double far = dmax > dmin ? (mid_depth(j) - dmin) / (dmax - dmin) : 0.0;
    const double fade = 0.35 * far;
    c = {c.r + (255 - c.r) * fade, c.g + (255 - c.g) * fade, c.b + (255 - c.b) * fade};
    cv.Line(sx(a), sy(a), sx(b), sy(b), o.line_width * 0.5, c);
  }
  // Head: a disk on the highest centre-line leaf, if any.
  int head = -1;
  for (int j = 0; j < J; ++j)
    if (g.side[j] == Side::Centre && sk.Children(j).empty() &&
        (head < 0 || g.pose.position(frame, j).y() > g.pose.position(frame, head).y()))
      head = j;
  if (head >= 0) {
    const Eigen::Vector3d& h = g.pose.position(frame, head);
    cv.Disk(sx(h), sy(h), std::max(3.0, 0.045 * g.body * scale), kCentre);
  }
  // Contacts.
  const int last = g.pose.num_frames - 1;
  for (int j = 0; j < J; ++j) {
    if (!g.foot_candidate[j]) continue;
    const Eigen::Vector3d& p = g.pose.position(frame, j);
    if (p.y() - g.floor > o.contact_height * g.body) continue;
    const int f0 = std::max(0, frame - 1), f1 = std::min(last, frame + 1);
    double speed = 0;
    if (f1 > f0)
      speed = (g.pose.position(f1, j) - g.pose.position(f0, j)).norm() * g.fps / (f1 - f0);
    if (speed > o.contact_speed * g.body) continue;
    cv.Disk(sx(p), sy(p), o.line_width * 0.5 + 2.5, kContact);
  }
  cv.ResetClip();
}

}  // namespace

void RenderOptions::Validate() const {
  if (frames < 1 || frames > 200) throw UsageError("render: frames must be 1..200");
  if (panel_height < 40 || panel_height > 4000)
    throw UsageError("render: panel height must be 40..4000 pixels");
  if (!side_view && !front_view) throw UsageError("render: no view selected");
  if (!(line_width > 0 && line_width < 50)) throw UsageError("render: line width must be 0..50");
  if (!(contact_height >= 0) || !(contact_speed >= 0))
    throw UsageError("render: contact thresholds must be >= 0");
  for (int f : frame_indices)
    if (f < 0) throw UsageError("render: frame indices must be >= 0");
}

Image RenderFilmstrip(const std::vector<RenderRow>& rows, const RenderOptions& o) {
  o.Validate();
  if (rows.empty()) throw UsageError("render: nothing to draw");
  for (const auto& r : rows) {
    if (!r.skeleton || !r.motion) throw UsageError("render: a row lacks its skeleton or motion");
    if (r.motion->num_joints != r.skeleton->num_joints())
      throw UsageError("render: motion has " + std::to_string(r.motion->num_joints) +
                       " joints, skeleton " + std::to_string(r.skeleton->num_joints()));
    if (r.motion->num_frames < 1) throw UsageError("render: a motion has no frames");
    r.motion->Validate();
  }
  const int ph = o.panel_height;
  const int pw = static_cast<int>(std::lround(ph * 0.6));
  const int views = (o.side_view ? 1 : 0) + (o.front_view ? 1 : 0);
  const int columns = o.frame_indices.empty() ? o.frames : static_cast<int>(o.frame_indices.size());
  const double text_scale = std::max(1.0, ph / 110.0);
  double label_w = 0;
  for (const auto& r : rows)
    label_w =
        std::max(label_w, Canvas::TextWidth(r.label) * text_scale + (r.label.empty() ? 0 : 16));
  const int lw = static_cast<int>(std::ceil(label_w));
  const int caption = static_cast<int>(std::ceil(12 * text_scale));
  const int row_h = views * ph + caption;
  // The header: the title, then the colour key, each entry a swatch and its name.
  const int header = static_cast<int>(std::ceil(16 * text_scale));
  const struct {
    const char* name;
    Rgb colour;
    bool disk;
  } key[] = {{"left", kLeft, false}, {"right", kRight, false}, {"foot contact", kContact, true}};
  const double swatch = 14 * text_scale, gap = 10 * text_scale;
  double key_w = 0;
  for (const auto& k : key)
    key_w += swatch + 4 * text_scale + Canvas::TextWidth(k.name) * text_scale + gap;
  const double title_w = o.title.empty() ? 0 : Canvas::TextWidth(o.title) * text_scale + 3 * gap;
  const int width = std::max(lw + columns * pw, static_cast<int>(std::ceil(8 + title_w + key_w)));
  Canvas cv(width, header + static_cast<int>(rows.size()) * row_h, kBackground);
  {
    const double ty = (header - Canvas::kTextHeight * text_scale) * 0.5;
    cv.Text(8, ty, o.title, text_scale, kText);
    double x = width - key_w;
    const double mid = header * 0.5;
    for (const auto& k : key) {
      if (k.disk)
        cv.Disk(x + swatch * 0.5, mid, 0.5 * o.line_width + 2.5, k.colour);
      else
        cv.Line(x, mid, x + swatch, mid, 0.5 * o.line_width, k.colour);
      x += swatch + 4 * text_scale;
      cv.Text(x, ty, k.name, text_scale, kText);
      x += Canvas::TextWidth(k.name) * text_scale + gap;
    }
    cv.Rect(0, header - 1, width, header, kFloor);
  }
  for (std::size_t ri = 0; ri < rows.size(); ++ri) {
    const Skeleton& sk = *rows[ri].skeleton;
    const Motion& m = *rows[ri].motion;
    const RowGeometry g = Analyse(sk, m);
    const int y0 = header + static_cast<int>(ri) * row_h;
    if (ri > 0) cv.Rect(0, y0, width, y0 + 1, kFloor);
    cv.Text(8, y0 + ph * views * 0.5 - 4 * text_scale, rows[ri].label, text_scale, kText);
    const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
    // Side view: facing points to screen right; the viewer stands at the figure's right.
    const View side{g.facing, up.cross(g.facing)};
    // Front view: the viewer faces the figure; its left appears on screen right.
    const View front{up.cross(g.facing), -g.facing};
    for (int c = 0; c < columns; ++c) {
      int f;
      if (!o.frame_indices.empty())
        f = std::min(o.frame_indices[c], m.num_frames - 1);
      else
        f = columns == 1 ? 0
                         : static_cast<int>(std::lround(static_cast<double>(c) *
                                                        (m.num_frames - 1) / (columns - 1)));
      const int x0 = lw + c * pw;
      int y = y0;
      if (o.side_view) {
        DrawPanel(cv, sk, g, f, side, x0, y, pw, ph, o);
        y += ph;
      }
      if (o.front_view) DrawPanel(cv, sk, g, f, front, x0, y, pw, ph, o);
      if (c == 0) {  // the views' names, in the first column
        int vy = y0 + 3;
        for (const char* name : {o.side_view ? "side" : nullptr, o.front_view ? "front" : nullptr})
          if (name) {
            cv.Text(x0 + 4, vy, name, text_scale, kFloor);
            vy += ph;
          }
      }
      const std::string cap = "frame " + std::to_string(f + 1);  // 1-based, as the CLI counts
      cv.Text(x0 + pw * 0.5 - Canvas::TextWidth(cap) * text_scale * 0.5, y0 + views * ph + 1, cap,
              text_scale, kFloor);
    }
  }
  return cv.Take();
}

Image RenderFilmstrip(const Skeleton& skeleton, const Motion& motion, const RenderOptions& o) {
  return RenderFilmstrip(std::vector<RenderRow>{{&skeleton, &motion, ""}}, o);
}

std::string EncodePng(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw UsageError("png: image size does not match its pixels");
  std::string out;
  auto sink = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data),
                                           static_cast<std::size_t>(size));
  };
  if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 3, image.rgb.data(),
                              image.width * 3))
    throw IoError("png: encoding failed");
  return out;
}

void WritePng(const std::string& path, const Image& image) {
  WriteFileAtomic(path, EncodePng(image));
}

}  // namespace mocap
