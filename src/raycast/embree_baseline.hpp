// Private (bench and tests only): the Embree caster with a chosen query strategy, so that the
// benchmark compares strategies on one identical scene. The product uses kPacket16Sorted.
#pragma once

#include <memory>

#include "sightline/raycast/ray_caster.hpp"

namespace sightline::raycast_detail {

enum class EmbreeStrategy {
  kPacket16Sorted,     ///< targets of one origin sorted along a 3-D Morton curve, rtcOccluded16
  kPacket16DirSorted,  ///< sorted by ray direction (2-D Morton of the octahedral map), packets
  kPacket16,           ///< rtcOccluded16 packets in the given order
  kStream1M,           ///< rtcOccluded1M over the whole batch (coherent context flag)
  kSingle,             ///< the plain baseline: one rtcOccluded1 per segment
};

std::unique_ptr<RayCaster> make_embree_caster(const TriangleMesh& mesh,
                                              const RayCasterOptions& options,
                                              EmbreeStrategy strategy);

}  // namespace sightline::raycast_detail
