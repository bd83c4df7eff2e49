// Progressive rendering to a noise target (issue 20, `render --noise X`),
// and the noise estimate every render reports.
//
// The samples of a pixel are rendered in passes that continue one sequence
// (RenderOptions::first_sample): first two halves, then passes as large as
// all before, so that the image always consists of two equal blocks of
// samples, A (all but the last pass) and B (the last). Their difference
// estimates the image's error whatever the sampling pattern (Dammertz,
// Hanika, Keller & Lensch 2010, "A hierarchical automatic stopping
// condition for Monte Carlo global illumination"; Cycles' adaptive
// sampling): with n_A and n_B samples, E[(A - B)²] n_A n_B / (n_A + n_B)² is
// the mean's variance. A per-sample variance would overstate the error of
// stratified camera samples (the path tracer's and the gather's scrambled
// (0,2)-sequence) fourfold at 256 spp (bench views); the halves do not.
//
// The noise of an image is a per-pixel figure: each pixel's squared error
// relative to its luminance, averaged over the 5 x 5 pixels about it (one
// pixel's difference is a single degree of freedom), and of those the 95th
// percentile. A pixel darker than a tenth of the image's mean luminance is
// held to the target of a tenth of the mean, so that black corners do not
// ask for endless samples.
#pragma once
#include <functional>

#include "core/image.h"
#include "solvers/views/path_tracer.h"

namespace radsim {

// The noise (above) of the mean of images a and b of na and nb samples.
double half_difference_noise(const Image& a, double na, const Image& b, double nb);
// The same statistic of the true error against a reference (tests, bench):
// the pixels' squared error relative to the reference, window-averaged.
double relative_error_p95(const Image& img, const Image& ref);

// One pass: the renderer with these options (spp, first_sample).
using RenderPass = std::function<Image(const RenderOptions&, RenderStats*, Image*)>;

struct ProgressiveResult {
    int spp = 0;        // samples per pixel in the image
    int passes = 0;     // passes rendered
    double noise = -1;  // the noise estimate; -1 with one sample per pixel (no halves)
    bool met = false;   // noise <= target
};

// Passes from opt.spp samples per pixel (two halves), doubling, until the
// noise is at most `target` or max_spp is reached (the last pass cut to
// fit). With target = infinity, opt.spp samples in two halves: one render,
// with its noise estimate. stats sum over the passes; *variance as a
// single render's (per sample).
Image render_progressive(const RenderPass& pass, RenderOptions opt, double target, int max_spp,
                         RenderStats* stats, Image* variance, ProgressiveResult* result);

}  // namespace radsim
