// The binding contract of every kernel: one number per buffer, the same in every kernel
// that binds it, and the ids of the specialization constants the host sets (sizes). The C++
// mirror is compute/bindings.hpp; tests/compute/bindings_test.cpp checks that the two agree and
// that no kernel writes a literal binding number or workgroup size. All buffers are in
// descriptor set 0: std430 storage buffers, except the read-only records and tables the swatch
// kernels read per pixel (BINDING_MATERIALS, BINDING_ENV_TEXELS, BINDING_LUT, BINDING_ENV_TABLE,
// BINDING_SEGMENTS),
// which the kernels that read them declare as uniform texel buffers (RGBA32F), and the
// environment's layout (BINDING_ENV_LAYOUT), a uniform block (std140: for EnvLayout's ivec4 and
// vec4 arrays the same bytes as std430), read at the same index by every invocation, which
// lavapipe loads once instead of lane by lane (compute/shader_interface.hpp).
#ifndef SWATCHD_BINDINGS_GLSL
#define SWATCHD_BINDINGS_GLSL

// What the swatch kernels read.
#define BINDING_MATERIALS 0       // GpuMaterial per job, in variant-sorted order
#define BINDING_ENV_TEXELS 1      // prefiltered environment levels (prefilter.comp writes them)
#define BINDING_ENV_LAYOUT 2      // EnvLayout: where each level is
#define BINDING_ENV_CDF 3         // luminance CDFs of level 0 (Monte Carlo light sampling)
#define BINDING_LUT 4             // the GGX split-sum table (brdf_lut.comp writes it)
#define BINDING_SHEEN_LUT 5       // sheen directional albedo
#define BINDING_TEXTURE_TABLE 6   // GpuTexture per texture
#define BINDING_TEXELS 7          // every texture's levels, RGBA8 per uint
#define BINDING_MATERIAL_SLOTS 8  // GpuTextureSlot per job and slot
#define BINDING_ENV_TABLE 19      // the environment per pixel of a plain swatch (env_table.comp)
#define BINDING_SEGMENTS 20       // swatch.comp: the pixel rows each dispatch shades (split_sum.cpp)

// What they write.
#define BINDING_LINEAR 9        // linear RGBA per pixel (split sum writes, tonemap.comp reads)
#define BINDING_TRUNCATION 10   // split sum: radiance lost to truncated interior bounces
#define BINDING_ACCUMULATOR 11  // Monte Carlo: sum of batch means
#define BINDING_MOMENTS 12      // Monte Carlo: sum of squared batch-mean luminance
#define BINDING_BATCH_SUM 13    // Monte Carlo: the open batch
#define BINDING_DISPLAY 14      // tone-mapped RGBA8 per pixel

// The prefilter's source (it writes BINDING_ENV_TEXELS).
#define BINDING_PREFILTER_SOURCE 15         // the source mip chain
#define BINDING_PREFILTER_SOURCE_LAYOUT 16  // where each source level is

// Test kernels (optics_probe.comp, texture_probe.comp).
#define BINDING_PROBE_QUERIES 17
#define BINDING_PROBE_RESULTS 18

// Specialization constant ids. Sizes are set by the host at pipeline creation; a kernel whose
// constants the host does not all set is refused (compute/vulkan_device.cpp), so the defaults
// in the shaders are never used.
#define SPEC_WORKGROUP_X 0  // layout(local_size_x_id = SPEC_WORKGROUP_X, ...) in;
#define SPEC_WORKGROUP_Y 1
#define SPEC_LUT_SIZE 2        // grid points per axis of the GGX table
#define SPEC_SHEEN_LUT_SIZE 3  // grid points per axis of the sheen table
// swatch.comp's backdrop, tone mapper and matte (backdrop.glsl and tonemap.glsl codes): constants
// of the pipeline, not push constants, so that the compiler drops the code of the others.
// lavapipe runs both sides of every branch its SIMD lanes could take differently, masked, so a
// push-constant choice ran every backdrop and every tone mapper for every pixel.
#define SPEC_BACKGROUND 4
#define SPEC_TONEMAP 5
#define SPEC_MATTE 6
// swatch.comp's supersampling grid (1: analytic coverage) and the class of the segments a
// dispatch shades (swatch.comp's SEGMENTS_*), constants for the same reason.
#define SPEC_AA_GRID 7
#define SPEC_SEGMENTS 8

#endif
