/* The drawn-ahead random words and the fast steps of the mean-field model against their
 * references, to the bit:
 *   - grains_rng_u64_fill (AVX-512 blocks where the machine has them) and its scalar
 *     form give the words of one grains_rng_u64 call each, and leave the same stream;
 *   - grains_rng_unread puts a stream back where the calls were that many words earlier;
 *   - grains_model_advance (words from buffers, sums in registers) leaves the state that
 *     grains_model_advance_reference (a call per word) leaves: velocities, momentum,
 *     energy sums, counters and every stream, including where below32 redraws (large N)
 *     and where a step gives up (a frozen gas: the words drawn ahead go back). */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grains/model.h"
#include "grains/rng.h"

static void assert_same_stream(const grains_rng *a, const grains_rng *b)
{
    assert_true(a->key[0] == b->key[0] && a->key[1] == b->key[1]);
    assert_true(a->counter == b->counter);
    assert_int_equal(a->has_spare, b->has_spare);
    assert_true(a->spare == b->spare);
}

/* the stream's position in words (the next draw is word number this) */
static uint64_t word_position(const grains_rng *r) { return 2 * r->counter - (r->has_spare ? 1u : 0u); }

static void u64_fill_is_one_call_per_word(void **state)
{
    (void)state;
    const size_t counts[] = {0, 1, 2, 3, 15, 16, 17, 31, 32, 33, 47, 100, 513};
    uint64_t got[513], ref[513], scalar[513];
    for (int start = 0; start < 3; ++start) /* 0, 1 or 2 words drawn before: with and without a spare */
        for (size_t c = 0; c < sizeof counts / sizeof counts[0]; ++c) {
            grains_rng calls, fill, fill_scalar;
            grains_rng_init(&calls, 99 + c, "model-heat");
            for (int k = 0; k < start; ++k) (void)grains_rng_u64(&calls);
            fill = fill_scalar = calls;
            for (size_t k = 0; k < counts[c]; ++k) ref[k] = grains_rng_u64(&calls);
            grains_rng_u64_fill(&fill, got, counts[c]);
            grains_rng_u64_fill_scalar(&fill_scalar, scalar, counts[c]);
            for (size_t k = 0; k < counts[c]; ++k) {
                assert_true(got[k] == ref[k]);
                assert_true(scalar[k] == ref[k]);
            }
            assert_same_stream(&fill, &calls);
            assert_same_stream(&fill_scalar, &calls);
            /* and the streams go on alike */
            assert_true(grains_rng_u64(&fill) == grains_rng_u64(&calls));
        }
}

static void unread_goes_back_to_the_earlier_stream(void **state)
{
    (void)state;
    for (uint64_t drawn = 0; drawn < 40; ++drawn)
        for (uint64_t back = 0; back <= drawn; ++back) {
            grains_rng a, earlier = {0}; /* set in the loop or below; zero so -O3 sees it set */
            grains_rng_init(&a, 5, "model-pairs");
            uint64_t words[40];
            for (uint64_t k = 0; k < drawn; ++k) {
                if (k == drawn - back) earlier = a;
                words[k] = grains_rng_u64(&a);
            }
            if (back == 0) earlier = a;
            grains_rng_unread(&a, back);
            assert_same_stream(&a, &earlier);
            for (uint64_t k = drawn - back; k < drawn; ++k) assert_true(grains_rng_u64(&a) == words[k]);
        }
}

static grains_model_params params(int64_t n, int64_t heatings, int64_t collisions)
{
    grains_model_params p;
    char err[GRAINS_ERR_LEN];
    assert_int_equal(grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err), 0);
    p.n = n;
    p.heatings = heatings;
    p.collisions = collisions;
    p.eta = 0.4;
    if (grains_model_resolve(&p, err, sizeof err) != 0) fail_msg("%s", err);
    return p;
}

static void assert_same_model(const grains_model *a, const grains_model *b)
{
    assert_true(a->n == b->n);
    assert_memory_equal(a->w, b->w, (size_t)a->n * sizeof *a->w);
    assert_memory_equal(&a->momentum, &b->momentum, sizeof a->momentum);
    assert_memory_equal(&a->energy_in, &b->energy_in, sizeof(double));
    assert_memory_equal(&a->energy_in_c, &b->energy_in_c, sizeof(double));
    assert_memory_equal(&a->energy_lost, &b->energy_lost, sizeof(double));
    assert_memory_equal(&a->energy_lost_c, &b->energy_lost_c, sizeof(double));
    assert_true(a->collisions == b->collisions && a->heatings == b->heatings && a->steps == b->steps);
    assert_true(a->discarded == b->discarded && a->rejected == b->rejected);
    assert_same_stream(&a->pairs, &b->pairs);
    assert_same_stream(&a->impact, &b->impact);
    assert_same_stream(&a->heat, &b->heat);
    assert_same_stream(&a->accept, &b->accept);
}

/* Both forms from the same state, in chunks of `chunk` steps (as the runs call them,
 * recentring between chunks). Returns the heat stream's words beyond two per heating
 * (below32's redraws). */
static uint64_t compare_advance(const grains_model_params *p, uint64_t seed, uint64_t chunks, uint64_t chunk,
                                int frozen)
{
    grains_model fast, ref;
    assert_int_equal(grains_model_init(&fast, p, seed), 0);
    assert_int_equal(grains_model_init(&ref, p, seed), 0);
    if (frozen) {
        /* every velocity the same: no pair can collide, the first step gives up */
        for (int64_t i = 0; i < fast.n; ++i) fast.w[i] = ref.w[i] = vec2(0.25, -0.5);
        fast.momentum = ref.momentum = vec2(0.25 * (double)fast.n, -0.5 * (double)fast.n);
    }
    uint64_t heat0 = word_position(&fast.heat);
    for (uint64_t k = 0; k < chunks; ++k) {
        grains_model_advance(&fast, chunk);
        grains_model_advance_reference(&ref, chunk);
        assert_same_model(&fast, &ref);
        grains_model_recentre(&fast);
        grains_model_recentre(&ref);
    }
    uint64_t extra = word_position(&fast.heat) - heat0 - 2 * fast.heatings;
    grains_model_free(&fast);
    grains_model_free(&ref);
    return extra;
}

static void fast_steps_are_the_reference_steps(void **state)
{
    (void)state;
    /* q = 120 (fcompare's model runs), q = 5 and 0.5 (collapse), q = 0.0005, no heating */
    const int64_t ns[] = {350, 500, 500, 500, 200};
    const int64_t hs[] = {6016, 10, 1, 1, 0};
    const int64_t cs[] = {25, 1, 1, 1000, 7};
    const uint64_t chunk[] = {3, 250, 250, 1, 40};
    for (int c = 0; c < 5; ++c) {
        grains_model_params p = params(ns[c], hs[c], cs[c]);
        compare_advance(&p, 17 + (uint64_t)c, 6, chunk[c], 0);
    }
}

/* n = 300001: below32 redraws with probability about n / 2^32 per draw, ~ 7e-5; 4e5
 * heatings make about 28 redraws from the heat stream (and some from the pairs). */
static void redraws_take_the_next_words(void **state)
{
    (void)state;
    grains_model_params p = params(300001, 20000, 500);
    uint64_t extra = compare_advance(&p, 3, 4, 5, 0);
    print_message("heat stream redraws: %llu\n", (unsigned long long)extra);
    assert_true(extra > 0);
}

/* A frozen gas: the collisions of the step give up after STALL_LIMIT (1e7) candidates,
 * fewer than the C = 1.5e7 the readers were promised, so the buffers still hold words
 * drawn ahead that were not used: they must go back to the streams. */
static void a_step_that_gives_up_returns_its_words(void **state)
{
    (void)state;
    grains_model_params p = params(20, 5, 15000000);
    compare_advance(&p, 8, 1, 1, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(u64_fill_is_one_call_per_word),
        cmocka_unit_test(unread_goes_back_to_the_earlier_stream),
        cmocka_unit_test(fast_steps_are_the_reference_steps),
        cmocka_unit_test(redraws_take_the_next_words),
        cmocka_unit_test(a_step_that_gives_up_returns_its_words),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
