// Statistical tests of the curand-compatible layer (include/curand_kernel.h, include/curand.h):
// the moments of its uniform and normal numbers, the range of the uniforms, and the independence
// of the streams of neighbouring threads (consecutive seeds, as CellSim3D's per-node states get
// from one MT19937 stream, and the worst case of seeds 0, 1, 2, ...) and of subsequences.
// Exits with status 1 and a message naming the failed check. Built and run by run.sh.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "curand.h"

static int failures = 0;

static void check(bool ok, const char* what, double value, double lo, double hi) {
    std::printf("%-58s %12.6g  in [%.6g, %.6g]  %s\n", what, value, lo, hi, ok ? "ok" : "FAIL");
    if (!ok) ++failures;
}

static void within(const char* what, double value, double expect, double tol) {
    check(std::fabs(value - expect) <= tol, what, value, expect - tol, expect + tol);
}

int main() {
    const int n = 4'000'000;

    // Uniform numbers of one stream: range (0, 1], mean 1/2, variance 1/12, and a flat histogram.
    {
        curandState s;
        curand_init(12345ull, 0, 0, &s);
        double sum = 0, sum2 = 0, lo = 2, hi = -1;
        std::vector<long> bins(100, 0);
        for (int i = 0; i < n; ++i) {
            const double u = curand_uniform(&s);
            sum += u;
            sum2 += u * u;
            lo = std::fmin(lo, u);
            hi = std::fmax(hi, u);
            ++bins[std::min(99, static_cast<int>(u * 100))];
        }
        const double mean = sum / n, var = sum2 / n - mean * mean;
        // 5 standard errors: sd(u) / sqrt(n) = 0.2887 / 2000 and sd(u^2)-based for the variance.
        within("uniform mean", mean, 0.5, 5 * 0.2887 / std::sqrt(n));
        within("uniform variance", var, 1.0 / 12, 5 * 0.0745 / std::sqrt(n));
        check(lo > 0 && hi <= 1, "uniform range: smallest value > 0", lo, 0, 1);
        check(lo > 0 && hi <= 1, "uniform range: largest value <= 1", hi, 0, 1);
        double chi2 = 0;
        const double e = n / 100.0;
        for (long b : bins) chi2 += (b - e) * (b - e) / e;
        // 99 degrees of freedom: the 99.99 % quantile is about 160.
        check(chi2 < 160, "uniform histogram chi-squared (99 dof)", chi2, 0, 160);
    }

    // Normal numbers: mean 0, variance 1, skewness 0, kurtosis 3, and the tail fraction.
    {
        curandState s;
        curand_init(777ull, 0, 0, &s);
        double m1 = 0, m2 = 0, m3 = 0, m4 = 0, tail = 0;
        for (int i = 0; i < n; ++i) {
            const double x = curand_normal(&s);
            m1 += x;
            m2 += x * x;
            m3 += x * x * x;
            m4 += x * x * x * x;
            tail += std::fabs(x) > 3.0;
        }
        m1 /= n;
        m2 /= n;
        m3 /= n;
        m4 /= n;
        const double se = 1 / std::sqrt(n);
        within("normal mean", m1, 0, 5 * se);
        within("normal variance", m2, 1, 5 * std::sqrt(2.0) * se);
        within("normal third moment", m3, 0, 5 * std::sqrt(15.0) * se);
        within("normal fourth moment", m4, 3, 5 * std::sqrt(96.0) * se);
        // P(|x| > 3) = 0.0026998; binomial standard error.
        const double p = 0.0026998;
        within("normal fraction beyond 3 sigma", tail / n, p, 5 * std::sqrt(p * (1 - p) / n));
        // The pair of one Box–Muller draw: the second is kept for the next call.
        curandState a;
        curand_init(5ull, 0, 0, &a);
        (void)curand_normal(&a);
        const float kept = a.boxmuller_extra;
        check(a.boxmuller_flag == 1, "second normal of a pair kept", a.boxmuller_flag, 1, 1);
        const float next = curand_normal(&a);
        check(next == kept && a.boxmuller_flag == 0, "kept normal returned by the next call", next,
              kept, kept);
    }

    // Streams of neighbouring threads: correlation between the k-th numbers of streams seeded
    // with consecutive integers (as thread i and i+1), for uniforms and normals, and the mean
    // of each stream's first numbers across many streams.
    for (int mode = 0; mode < 2; ++mode) {
        const int streams = 20000, depth = 50;
        std::vector<curandState> st(streams);
        std::vector<unsigned> seeds(streams);
        if (mode == 0) {
            for (int i = 0; i < streams; ++i) seeds[i] = i;
        } else {
            curandGenerator_t g;
            curandCreateGenerator(&g, CURAND_RNG_PSEUDO_MT19937);
            curandSetPseudoRandomGeneratorSeed(g, 1);
            curandGenerate(g, seeds.data(), seeds.size());
            curandDestroyGenerator(g);
        }
        for (int i = 0; i < streams; ++i) curand_init(seeds[i], 0, 0, &st[i]);
        std::vector<double> x(static_cast<size_t>(streams) * depth);
        for (int i = 0; i < streams; ++i)
            for (int k = 0; k < depth; ++k) x[static_cast<size_t>(i) * depth + k] = curand_normal(&st[i]);
        double c = 0, c0 = 0, first = 0;
        long pairs = 0;
        for (int i = 0; i + 1 < streams; ++i)
            for (int k = 0; k < depth; ++k) {
                c += x[static_cast<size_t>(i) * depth + k] * x[static_cast<size_t>(i + 1) * depth + k];
                ++pairs;
            }
        for (int i = 0; i < streams; ++i) {
            first += x[static_cast<size_t>(i) * depth];
            c0 += x[static_cast<size_t>(i) * depth] * x[static_cast<size_t>(i) * depth + 1];
        }
        c /= pairs;
        c0 /= streams;
        first /= streams;
        const char* names[2][3] = {
            {"seeds 0,1,2,...: correlation of stream i and i+1", "seeds 0,1,2,...: mean of first normals",
             "seeds 0,1,2,...: lag-1 correlation within streams"},
            {"MT19937 seeds: correlation of stream i and i+1", "MT19937 seeds: mean of first normals",
             "MT19937 seeds: lag-1 correlation within streams"}};
        within(names[mode][0], c, 0, 5 / std::sqrt(static_cast<double>(pairs)));
        within(names[mode][1], first, 0, 5 / std::sqrt(static_cast<double>(streams)));
        within(names[mode][2], c0, 0, 5 / std::sqrt(static_cast<double>(streams)));
    }

    // Subsequences of one seed are distinct, uncorrelated streams; the offset skips draws.
    {
        const int m = 200000;
        curandState a, b, c;
        curand_init(42ull, 0, 0, &a);
        curand_init(42ull, 1, 0, &b);
        curand_init(42ull, 0, 3, &c);
        double r = 0;
        for (int i = 0; i < m; ++i) r += curand_normal(&a) * curand_normal(&b);
        within("subsequences 0 and 1: correlation", r / m, 0, 5 / std::sqrt(static_cast<double>(m)));
        curandState d;
        curand_init(42ull, 0, 0, &d);
        for (int i = 0; i < 3; ++i) (void)curand(&d);
        const bool same = curand(&d) == curand(&c);
        check(same, "offset 3 equals three draws skipped", same, 1, 1);
        curandState z;
        curand_init(0ull, 0, 0, &z);
        const bool nonzero = (z.v[0] | z.v[1] | z.v[2] | z.v[3] | z.v[4]) != 0;
        check(nonzero, "seed 0 gives a non-zero xorshift state", nonzero, 1, 1);
    }

    // The xorshift recurrence itself: from Marsaglia's example state (x, y, z, w, v) =
    // (123456789, 362436069, 521288629, 88675123, 5783321) and d = 6615241, the first output is
    // v' + d' computed by hand from the published recurrence t = x ^ (x >> 2),
    // v' = (v ^ (v << 4)) ^ (t ^ (t << 1)), d' = d + 362437.
    {
        curandState s{};
        s.v[0] = 123456789u;
        s.v[1] = 362436069u;
        s.v[2] = 521288629u;
        s.v[3] = 88675123u;
        s.v[4] = 5783321u;
        s.d = 6615241u;
        const unsigned t = 123456789u ^ (123456789u >> 2);
        const unsigned v = (5783321u ^ (5783321u << 4)) ^ (t ^ (t << 1));
        const unsigned want = v + 6615241u + 362437u;
        const unsigned got = curand(&s);
        check(got == want && s.v[0] == 362436069u && s.v[3] == 5783321u,
              "xorwow recurrence (Marsaglia 2003, shifts 2, 1, 4)", got, want, want);
    }

    if (failures) {
        std::printf("%d check(s) failed\n", failures);
        return 1;
    }
    std::printf("all checks passed\n");
    return 0;
}
