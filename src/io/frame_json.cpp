#include <predmap/common/error.h>
#include <predmap/io/frame_json.h>
#include <predmap/io/json.h>

#include <cmath>
#include <iomanip>
#include <limits>

namespace predmap {

namespace {

const char* modelName(MotionModel::Kind k) {
  switch (k) {
    case MotionModel::Kind::Static: return "static";
    case MotionModel::Kind::Linear: return "linear";
    case MotionModel::Kind::Parabolic: return "parabolic";
    default: return "none";
  }
}

void writeSegments(std::ostream& o, const SegmentationResult& seg) {
  o << "  \"segments\": [";
  for (std::size_t i = 0; i < seg.segments.size(); ++i) {
    const Segment& s = seg.segments[i];
    o << (i ? ",\n" : "\n") << "    {\"id\": " << s.id << ", \"class\": \""
      << (s.cls == CellClass::Planar ? "planar" : "non-planar") << "\", \"cells\": " << s.cell_count
      << ", \"centroid\": ";
    writeJsonArray(o, s.centroid, 3);
    o << ", \"plane\": ";
    writeJsonArray(o, s.plane, 4);
    o << ", \"deviation\": " << JsonNumber{s.deviation} << '}';
  }
  o << "\n  ],\n";
}

void writeObject(std::ostream& o, const Object& obj, const Track* track,
                 const PredictionMapSet& set) {
  const MotionModel model = track ? track->model : MotionModel();
  o << "    {\"track_id\": " << (track ? track->id : 0) << ", \"segments\": ";
  writeJsonArray(o, obj.segments, static_cast<int>(obj.segments.size()));
  o << ", \"centroid\": ";
  writeJsonArray(o, obj.centroid, 3);
  o << ", \"area\": " << JsonNumber{obj.area} << ", \"height\": " << JsonNumber{obj.height}
    << ", \"dynamic\": " << (model.dynamic() ? "true" : "false")
    << ", \"at_view_edge\": " << (obj.at_view_edge ? "true" : "false")
    << ",\n     \"motion\": {\"model\": \"" << modelName(model.kind)
    << "\", \"t_ref\": " << JsonNumber{model.t_ref} << ", \"origin\": ";
  writeJsonArray(o, model.origin, 2);
  o << ", \"direction\": ";
  writeJsonArray(o, model.direction, 2);
  o << ", \"half_acceleration\": " << JsonNumber{model.half_acceleration}
    << ", \"initial_speed\": " << JsonNumber{model.initial_speed}
    << ", \"stop_time\": " << JsonNumber{model.t_ref + model.stop_tau}
    << "},\n     \"predictions\": [";
  // The set's placements for dynamic objects; static ones stay where they are.
  const PredictionMapSet::PredictedObject* po = nullptr;
  for (const auto& p : set.objects())  // the first entry of a track is its nominal one
    if (track && p.track_id == track->id) {
      po = &p;
      break;
    }
  for (int k = 0; k < set.mapCount(); ++k) {
    const Eigen::Vector2f at = po ? set.placement(*po, k).position : obj.centroid.head<2>();
    const float growth = po ? set.placement(*po, k).growth : 0.f;
    o << (k ? ", " : "") << "{\"t\": " << JsonNumber{set.mapTime(k)}
      << ", \"x\": " << JsonNumber{at.x()} << ", \"y\": " << JsonNumber{at.y()}
      << ", \"growth\": " << JsonNumber{growth} << '}';
  }
  o << "]}";
}

}  // namespace

void writeFrameJson(std::ostream& o, const SegmentationResult& seg,
                    const std::vector<Object>& objects, const ObjectTracker& tracker,
                    const PredictionMapSet& set) {
  const GridGeometry& g = set.geometry();
  o << std::setprecision(std::numeric_limits<float>::max_digits10);
  o << "{\n  \"stamp\": " << JsonNumber{set.stamp()} << ",\n  \"grid\": {\"origin\": ";
  writeJsonArray(o, g.origin(), 2);
  o << ", \"resolution\": " << g.resolution() << ", \"rows\": " << g.rows()
    << ", \"cols\": " << g.cols() << "},\n";
  writeSegments(o, seg);
  o << "  \"maps\": {\"count\": " << set.mapCount() << ", \"time_step\": " << set.timeStep()
    << ", \"times\": [";
  for (int k = 0; k < set.mapCount(); ++k) o << (k ? ", " : "") << JsonNumber{set.mapTime(k)};
  o << "]},\n  \"objects\": [";
  const auto& object_tracks = tracker.objectTracks();
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const int j = i < object_tracks.size() ? object_tracks[i] : -1;
    const Track* track = j >= 0 ? &tracker.tracks()[j] : nullptr;
    o << (i ? ",\n" : "\n");
    writeObject(o, objects[i], track, set);
  }
  o << "\n  ]\n}\n";
  if (!o) throw Error("writeFrameJson: the stream failed");
}

}  // namespace predmap
