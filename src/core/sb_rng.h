/* Random numbers: xoshiro256** (Blackman and Vigna 2018) seeded through splitmix64.
 *
 * The whole state is four 64-bit words in a plain struct, so a run can checkpoint it
 * and continue the same sequence.  Uniform doubles on [0, 1) from the top 53 bits.
 */
#pragma once
#include <stdint.h>

typedef struct {
  uint64_t s[4];
} SbRng;

static inline uint64_t sb_rng_splitmix(uint64_t *x) {
  uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/* A generator for `seed` and stream `stream` (independent sequences per purpose). */
static inline void sb_rng_seed(SbRng *r, uint64_t seed, uint64_t stream) {
  uint64_t x = seed ^ (0xd1b54a32d192ed03ULL * (stream + 1));
  for (int i = 0; i < 4; i++)
    r->s[i] = sb_rng_splitmix(&x);
}

static inline uint64_t sb_rng_rotl(uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}

static inline uint64_t sb_rng_next(SbRng *r) {
  uint64_t *s = r->s, out = sb_rng_rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = sb_rng_rotl(s[3], 45);
  return out;
}

/* Uniform on [0, 1). */
static inline double sb_rng_uniform(SbRng *r) {
  return (double)(sb_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}
