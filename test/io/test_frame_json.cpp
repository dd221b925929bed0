// segments.json (frame_json.h), parsed back with a strict JSON reader and compared with the
// cycle it describes.
#include <predmap/common/error.h>
#include <predmap/io/frame_json.h>
#include <predmap/io/json.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <gtest/gtest.h>
#include <json/json.h>

#include <cmath>
#include <sstream>

using namespace predmap;

namespace {

// Strict JSON (no NaN, no comments, no trailing junk) or a test failure with the reason.
Json::Value parseStrict(const std::string& text) {
  Json::CharReaderBuilder builder;
  Json::CharReaderBuilder::strictMode(&builder.settings_);
  std::unique_ptr<Json::CharReader> reader(builder.newCharReader());
  Json::Value root;
  std::string errors;
  EXPECT_TRUE(reader->parse(text.data(), text.data() + text.size(), &root, &errors)) << errors;
  return root;
}

struct Cycle {
  PipelineConfig config;
  Pipeline pipeline;
  PredictionMapSet::ConstPtr set;
  explicit Cycle(const sim::Scenario& sc, double t0) : config(configFor(sc)), pipeline(config) {
    const sim::Simulation sim(sc.scene);
    for (int f = 0; f / 30.0 <= t0 + 1e-9; ++f)
      set = pipeline.update(sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights, f / 30.0);
  }
  static PipelineConfig configFor(const sim::Scenario& sc) {
    PipelineConfig c;
    c.grid = sc.grid;
    return c;
  }
  std::string json() const {
    std::ostringstream o;
    writeFrameJson(o, pipeline.segmentation(), pipeline.objects(), pipeline.tracker(), *set);
    return o.str();
  }
};

}  // namespace

TEST(FrameJson, DescribesTheCycleItWasWrittenFrom) {
  const Cycle cycle(sim::crossingScenario(), 0.5);
  const Json::Value j = parseStrict(cycle.json());
  const PredictionMapSet& set = *cycle.set;
  const GridGeometry& g = set.geometry();
  EXPECT_DOUBLE_EQ(j["stamp"].asDouble(), set.stamp());
  EXPECT_EQ(j["grid"]["rows"].asInt(), g.rows());
  EXPECT_EQ(j["grid"]["cols"].asInt(), g.cols());
  EXPECT_FLOAT_EQ(j["grid"]["resolution"].asFloat(), g.resolution());
  EXPECT_FLOAT_EQ(j["grid"]["origin"][0].asFloat(), g.origin().x());

  const auto& segments = cycle.pipeline.segmentation().segments;
  ASSERT_EQ(j["segments"].size(), segments.size());
  for (Json::ArrayIndex i = 0; i < j["segments"].size(); ++i) {
    const Json::Value& s = j["segments"][i];
    EXPECT_EQ(s["id"].asUInt(), segments[i].id);
    EXPECT_EQ(s["cells"].asUInt(), segments[i].cell_count);
    EXPECT_EQ(s["class"].asString(),
              segments[i].cls == CellClass::Planar ? "planar" : "non-planar");
    EXPECT_EQ(s["plane"].size(), 4u);
  }

  ASSERT_EQ(j["maps"]["count"].asInt(), set.mapCount());
  ASSERT_EQ(j["maps"]["times"].size(), static_cast<Json::ArrayIndex>(set.mapCount()));
  for (int k = 0; k < set.mapCount(); ++k)
    EXPECT_DOUBLE_EQ(j["maps"]["times"][k].asDouble(), set.mapTime(k));

  const auto& objects = cycle.pipeline.objects();
  ASSERT_EQ(j["objects"].size(), objects.size());
  int dynamic = 0;
  for (Json::ArrayIndex i = 0; i < objects.size(); ++i) {
    const Json::Value& o = j["objects"][i];
    EXPECT_FLOAT_EQ(o["centroid"][0].asFloat(), objects[i].centroid.x());
    ASSERT_EQ(o["predictions"].size(), static_cast<Json::ArrayIndex>(set.mapCount()));
    if (!o["dynamic"].asBool()) continue;
    ++dynamic;
    // A dynamic object's predictions are the set's placements of its track.
    const int track_id = o["track_id"].asInt();
    const PredictionMapSet::PredictedObject* po = nullptr;
    for (const auto& p : set.objects())  // the first entry: the nominal prediction
      if (p.track_id == track_id) {
        po = &p;
        break;
      }
    ASSERT_NE(po, nullptr) << "track " << track_id;
    for (int k = 0; k < set.mapCount(); k += 5) {
      EXPECT_FLOAT_EQ(o["predictions"][k]["x"].asFloat(), set.placement(*po, k).position.x());
      EXPECT_FLOAT_EQ(o["predictions"][k]["growth"].asFloat(), set.placement(*po, k).growth);
    }
    // stop_time: a number, or null for motion that does not stop.
    EXPECT_TRUE(o["motion"]["stop_time"].isNull() || o["motion"]["stop_time"].isDouble());
  }
  EXPECT_EQ(dynamic, static_cast<int>(set.predictedTracks()));
  EXPECT_GT(dynamic, 0);
}

TEST(FrameJson, NonFiniteNumbersAreNull) {
  Cycle cycle(sim::crossingScenario(), 0.2);
  // A segment whose plane fit is undefined (as for a segment of unknown cells).
  SegmentationResult seg = cycle.pipeline.segmentation();
  ASSERT_FALSE(seg.segments.empty());
  seg.segments[0].deviation = NAN;
  seg.segments[0].plane[0] = INFINITY;
  std::ostringstream o;
  writeFrameJson(o, seg, cycle.pipeline.objects(), cycle.pipeline.tracker(), *cycle.set);
  const Json::Value j = parseStrict(o.str());
  EXPECT_TRUE(j["segments"][0]["deviation"].isNull());
  EXPECT_TRUE(j["segments"][0]["plane"][0].isNull());
  EXPECT_TRUE(j["segments"][0]["plane"][1].isDouble());
}

TEST(FrameJson, AFailedStreamIsAnError) {
  const Cycle cycle(sim::crossingScenario(), 0.1);
  std::ostringstream o;
  o.setstate(std::ios::badbit);
  EXPECT_THROW(writeFrameJson(o, cycle.pipeline.segmentation(), cycle.pipeline.objects(),
                              cycle.pipeline.tracker(), *cycle.set),
               Error);
}

TEST(Json, NumbersStringsAndArrays) {
  std::ostringstream o;
  o << JsonNumber{1.5} << ' ' << JsonNumber{NAN} << ' ' << JsonNumber{INFINITY} << ' '
    << JsonNumber{-INFINITY} << ' ' << JsonNumber{-2.0};
  EXPECT_EQ(o.str(), "1.5 null null null -2");
  EXPECT_EQ(jsonString("a\"b\\c\n\x01"), "\"a\\\"b\\\\c\\u000a\\u0001\"");
  EXPECT_EQ(jsonString(""), "\"\"");
  std::ostringstream a;
  const float v[3] = {0.25f, NAN, 3.f};
  writeJsonArray(a, v, 3);
  EXPECT_EQ(a.str(), "[0.25, null, 3]");
  // And all of it parses as strict JSON.
  const Json::Value j =
      parseStrict("{\"s\": " + jsonString("q\"\t\\") + ", \"a\": " + a.str() + "}");
  EXPECT_EQ(j["s"].asString(), "q\"\t\\");
  EXPECT_TRUE(j["a"][1].isNull());
}
