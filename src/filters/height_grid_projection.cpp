// Explicit instantiation of HeightGridProjection for PCL's XYZ point types, so users do not
// compile the template (define PCL_NO_PRECOMPILE to use custom point types instead).
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/impl/height_grid_projection.hpp>

#include <pcl/impl/instantiate.hpp>

#ifndef PCL_NO_PRECOMPILE
PCL_INSTANTIATE(HeightGridProjection, PCL_XYZ_POINT_TYPES)
#endif
