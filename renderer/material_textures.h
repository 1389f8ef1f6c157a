#pragma once

// Procedural, seedable material textures (and image textures from files).
// Every procedural texture tiles seamlessly: the noise lattices are periodic
// over the texture. Row 0 of the returned image is texture coordinate v = 0.

#include <cstdint>

#include <opencv2/core.hpp>

#include "core/status.h"
#include "worlds/world.h"

namespace monofrontier::renderer {

// Metres of surface covered by one repeat of the material's texture (the
// shader divides surface UVs in metres by this).
double TextureRepeatMetres(const worlds::Material& material);

// A size×size CV_8UC3 texture in RGB order (not BGR: it is uploaded to GL
// as is). Same material, seed and size give the same bytes. Image materials
// are read from image_path and resized to size×size; a failure names the file.
Result<cv::Mat> MakeMaterialTexture(const worlds::Material& material, uint64_t seed, int size);

}  // namespace monofrontier::renderer
