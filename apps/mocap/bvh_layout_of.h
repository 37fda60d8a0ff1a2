// The channel layout a BVH document uses, so that commands rewriting a file keep its form.
#pragma once

#include "mocap/bvh.h"

namespace mocap_cli {

inline mocap::BvhChannelLayout LayoutOf(const mocap::BvhDocument& doc) {
  mocap::BvhChannelLayout layout;
  bool order_found = false, all = true;
  for (const auto& j : doc.joints) {
    if (j.is_end_site) continue;
    int rot = 0, pos = 0;
    mocap::EulerOrder order;
    for (auto c : j.channels) {
      if (mocap::IsRotation(c)) {
        if (rot < 3) order.axes[rot] = static_cast<mocap::Axis>(static_cast<int>(c) - 3);
        ++rot;
      } else {
        ++pos;
      }
    }
    if (!order_found && rot == 3) {
      layout.rotation_order = order;
      order_found = true;
    }
    if (j.parent >= 0 && pos == 0) all = false;
  }
  layout.all_translation = all;
  return layout;
}

}  // namespace mocap_cli
