#pragma once
/// \file map_images.h
/// \brief PNG renderings of the cycle's layers, like the paper's Figs. 4 and 5: the
/// planar / non-planar classes, the inflated edges, and the predicted footprints over the
/// horizon. All images share grid_png.h's orientation (+y up, +x right, one pixel a cell).
#include <predmap/io/grid_png.h>
#include <predmap/prediction/prediction_map_set.h>
#include <predmap/tracking/object_detection.h>

#include <vector>

namespace predmap {

/// Planar cells green, non-planar red, unknown black.
RgbImage renderClasses(const ClassGrid& classes);

/// The classes, darkened towards the edges: a cell at distance 0 from an edge is black,
/// one at the inflation radius (or farther) keeps its class colour. Throws predmap::Error
/// if the geometries differ or radius <= 0.
RgbImage renderEdges(const ClassGrid& classes, const DistanceGrid& edge_distance, float radius);

/// The base map's classes, dimmed, with every cell that a predicted dynamic object covers
/// in some map coloured by the earliest such map time: red now, through yellow, to blue at
/// the horizon (as in the paper's Fig. 5).
RgbImage renderPredictions(const PredictionMapSet& set);

/// The classes, dimmed, with the cells of each detected object in a colour of its own,
/// chosen by ids[i] (the track id of objects[i]; objects with equal ids share a colour), so
/// that two touching objects show as two. Throws predmap::Error if ids and objects differ
/// in size or an object's cell lies outside the grid.
RgbImage renderObjects(const ClassGrid& classes, const std::vector<Object>& objects,
                       const std::vector<int>& ids);

}  // namespace predmap
