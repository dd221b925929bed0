#pragma once
/// \file frame_json.h
/// \brief The JSON description of one cycle (predmap_process's segments.json): the grid
/// geometry, the segments, and the objects with their tracks, motion models and
/// predicted positions at each map time.
#include <predmap/prediction/prediction_map_set.h>
#include <predmap/segmentation/segment.h>
#include <predmap/tracking/object_tracker.h>

#include <ostream>
#include <vector>

namespace predmap {

/// Writes one cycle as a JSON object (non-finite numbers as null):
/// - "stamp", "grid": {origin [x, y], resolution, rows, cols};
/// - "segments": [{id, class ("planar" / "non-planar"), cells, centroid [x, y, z],
///   plane [a, b, c, d] (a x + b y + c z + d = 0), deviation}];
/// - "maps": {count, time_step, times [...]};
/// - "objects": [{track_id, segments [...], centroid [x, y, z], area, height, dynamic,
///   motion {model ("none" / "static" / "linear" / "parabolic"), t_ref, origin [x, y],
///   direction [x, y], half_acceleration, initial_speed (s(tau) = half_acceleration tau^2 +
///   initial_speed tau), stop_time (null if it does not stop)}, predictions [{t, x, y, growth}] at
///   each map time}].
/// objects are the cycle's detections and tracker the tracker after the cycle (its
/// objectTracks() index them). Throws predmap::Error if the stream fails.
void writeFrameJson(std::ostream& out, const SegmentationResult& seg,
                    const std::vector<Object>& objects, const ObjectTracker& tracker,
                    const PredictionMapSet& set);

}  // namespace predmap
