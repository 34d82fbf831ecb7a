#pragma once
/// \file render.hpp
/// Pictures of a result in 3D: a small software rasterizer that draws a UvMesh (io.hpp) from a
/// fixed 3/4 view, either colored by region (the segmentation picture) or textured with a
/// checkerboard in UV space (how the unwrapping stretches a texture). Single-threaded and
/// deterministic: the same mesh and options give the same pixels.

#include <cstdint>
#include <string>

#include "diskify/export.hpp"
#include "diskify/io.hpp"

namespace diskify {

enum class RenderMode {
  regions,  ///< every triangle in its region's region_color; region -1 (or no regions) grey
  checker   ///< a checkerboard over UV space, lightly tinted by the region's color
};

struct RenderOptions {
  int size = 512;  ///< picture side in pixels (square), 16 .. 8192; memory ~12 bytes per pixel
  /// Camera direction, in degrees. The camera looks at the bounding box centre from the
  /// direction (cos(el) sin(az), sin(el), cos(el) cos(az)): +y is up on screen, azimuth 0 and
  /// elevation 0 look along -z (the xy-plane head-on, x to the right), azimuth turns the camera
  /// about +y towards +x, elevation lifts it towards +y. The default is a 3/4 view from the
  /// front right, above. Elevation must be in -90 .. 90, azimuth is any finite angle.
  double azimuth = 35.0;
  double elevation = 25.0;
  RenderMode mode = RenderMode::regions;
  int checker_squares = 16;   ///< squares along u and along v over [0, 1]^2, 1 .. 4096
  double checker_tint = 0.3;  ///< how much of the region color the checker takes, 0 .. 1
  bool outlines = true;       ///< thin dark lines where the region changes and at silhouettes
};

/// The background every pixel without a triangle keeps.
constexpr std::uint8_t render_background[3] = {246, 246, 246};

/// Renders `mesh`: orthographic camera (see RenderOptions) fitted so the projection of the
/// mesh's finite points fills the picture with a 5% margin, z-buffer, each triangle flat-shaded
/// with a headlight and ambient light (shade = 0.3 + 0.7 |n . view|, so back faces of open
/// meshes are lit like front faces; exactly the color when the face looks at the camera).
/// Pixel centres inside a triangle (either winding) take its color; the nearest triangle wins,
/// the first in order on a tie. Checker UVs are interpolated linearly (exact for an orthographic
/// camera); a corner with uv index -1 reads (0, 0); a triangle with non-finite UVs is grey.
/// Triangles with a non-finite corner or zero projected area draw nothing. `uv_triangles` and
/// `region` may be empty (checker is then grey, regions grey) or have one entry per triangle.
/// An empty mesh gives the background. Throws diskify::Error(invalid_option) for options out
/// of range and Error(invalid_input) for out-of-range indices or lists of the wrong length.
Image render(const UvMesh& mesh, const RenderOptions& options = {});

/// render() then write_png(). The extension must be .png (any case), otherwise
/// Error(invalid_option).
void write_render(const std::string& path, const UvMesh& mesh, const RenderOptions& options = {});

}  // namespace diskify
