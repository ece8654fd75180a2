// Seeded sample sequences: the same (seed, pixel, swatch, batch, sample, dimension) always gives
// the same numbers, whatever the dispatch split, so renders are bit-reproducible.
//
// Each 2D sample is a shuffled, Owen-scrambled Sobol (0,2)-sequence point (Burley 2020,
// "Practical Hash-based Owen Scrambling"), one independent randomisation per (pixel, swatch,
// batch, dimension pair). Within a batch the points are stratified (randomised quasi-Monte
// Carlo); batches are independent, so the spread of batch means is an honest standard error.
#ifndef SWATCHD_RANDOM_GLSL
#define SWATCHD_RANDOM_GLSL
#extension GL_EXT_control_flow_attributes : require

uint pcg_hash(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

uint hash_combine(uint seed, uint v) { return seed ^ (pcg_hash(v) + 0x9e3779b9u + (seed << 6u) + (seed >> 2u)); }

// Laine-Karras style permutation: a nested uniform scramble of the reversed bits.
uint laine_karras(uint x, uint seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}
uint owen_scramble(uint x, uint seed) { return bitfieldReverse(laine_karras(bitfieldReverse(x), seed)); }

// The first two Sobol dimensions (van der Corput and its (0,2) partner) as 32-bit fractions,
// for an index below 64 (a batch). Unrolled: llvmpipe caps the iterations of a loop nest (every
// nested loop counts against the outermost loop's 65,535), so a per-sample loop here would
// silently end the sample loop early.
uvec2 sobol2(uint index) {
  uint x = bitfieldReverse(index);
  uint y = 0u;
  uint v = 0x80000000u;
  [[unroll]] for (int b = 0; b < 6; ++b) {
    y ^= v & (0u - ((index >> uint(b)) & 1u));
    v ^= v >> 1u;
  }
  return uvec2(x, y);
}

struct Sampler {
  uint seed;    // per pixel, swatch and batch
  uint index;   // sample index within the batch
  uint mask;    // batch size - 1 (a power of two, at most 64)
  uint dim;     // next dimension pair
};

Sampler sampler_start(uint seed, uvec2 pixel, uint swatch, uint batch, uint index, uint batch_size) {
  uint s = hash_combine(hash_combine(hash_combine(hash_combine(seed, pixel.x), pixel.y), swatch), batch);
  return Sampler(s, index, batch_size - 1u, 0u);
}

// Next 2D point in [0, 1)^2 (24-bit precision, never 1).
vec2 sample_2d(inout Sampler s) {
  uint seed = hash_combine(s.seed, s.dim++);
  // An Owen scramble permutes the low bits among themselves: a shuffle of the batch's indices.
  uint shuffled = owen_scramble(s.index, seed) & s.mask;
  uvec2 p = sobol2(shuffled);
  p.x = owen_scramble(p.x, hash_combine(seed, 1u));
  p.y = owen_scramble(p.y, hash_combine(seed, 2u));
  return vec2(p >> 8u) * (1.0 / 16777216.0);
}

#endif
