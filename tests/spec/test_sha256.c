/* SHA-256 against the FIPS 180-2 example vectors (Appendix B: "abc", the
 * 448-bit two-block message, one million 'a') and the empty message, plus
 * messages around the padding boundaries (55/56/63/64/65/119/120 bytes:
 * where the length field does or does not fit in the last block), whose
 * digests were taken from Python's hashlib, an independent implementation.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "common/sha256.h"

static void check_hex(const void *data, size_t len, const char *want)
{
    char hex[HC_SHA256_HEX_SIZE];
    hc_sha256_hex_of(data, len, hex);
    assert_string_equal(hex, want);
}

static void test_fips_abc(void **state)
{
    (void)state;
    check_hex("abc", 3,
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

static void test_fips_two_blocks(void **state)
{
    (void)state;
    const char *m = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    check_hex(m, strlen(m),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

/* One million 'a', fed in uneven pieces so that update's partial-block
 * path is exercised too. */
static void test_fips_million_a(void **state)
{
    (void)state;
    static char buf[1000];
    memset(buf, 'a', sizeof buf);
    hc_sha256_ctx ctx;
    unsigned char d[HC_SHA256_DIGEST_SIZE];
    char hex[HC_SHA256_HEX_SIZE];
    hc_sha256_init(&ctx);
    size_t done = 0, piece = 1;
    while (done < 1000000) {
        size_t n = piece;
        if (n > sizeof buf)
            n = sizeof buf;
        if (n > 1000000 - done)
            n = 1000000 - done;
        hc_sha256_update(&ctx, buf, n);
        done += n;
        piece = piece * 7 % 997 + 1;
    }
    hc_sha256_final(&ctx, d);
    hc_sha256_hex(d, hex);
    assert_string_equal(
        hex, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

static void test_empty(void **state)
{
    (void)state;
    check_hex("", 0,
              "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    check_hex(NULL, 0,
              "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

static void test_padding_boundaries(void **state)
{
    (void)state;
    static const struct {
        size_t n;
        const char *hex;
    } v[] = {
        {55, "e7313d333c272e639f790978283f9eb392e843d0f29b7016828bb1daa4aac70b"},
        {56, "4324d65f3c103567f5589c710bc08f8523f929a9272e3af36fc968e52abc6c27"},
        {63, "81c80242132f230c3bd41b3e63bbcff16107339549214a99614ff26664625055"},
        {64, "39e3d7b6b5d075d37d053ad89b24b41bef4f3c29760c84447cab3f3be1882241"},
        {65, "aacca6ff74fdbb296d165a45cecfa04e5127bc008770fbbdd48006f2d2fae95e"},
        {119, "9ce7368e4daf32341631b492e80359dc9f594b48453cd0dd5bf0b19279cc177e"},
        {120, "7836b787757e95e58b3ca5aec90b1b004e8deba1e50e9675af9cabf1a13a04b5"},
    };
    unsigned char msg[128];
    for (size_t i = 0; i < sizeof msg; i++)
        msg[i] = (unsigned char)((i * 7 + 3) & 0xff);
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        check_hex(msg, v[k].n, v[k].hex);
        /* The same bytes one at a time give the same digest. */
        hc_sha256_ctx ctx;
        unsigned char d[HC_SHA256_DIGEST_SIZE];
        char hex[HC_SHA256_HEX_SIZE];
        hc_sha256_init(&ctx);
        for (size_t i = 0; i < v[k].n; i++)
            hc_sha256_update(&ctx, msg + i, 1);
        hc_sha256_final(&ctx, d);
        hc_sha256_hex(d, hex);
        assert_string_equal(hex, v[k].hex);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fips_abc),
        cmocka_unit_test(test_fips_two_blocks),
        cmocka_unit_test(test_fips_million_a),
        cmocka_unit_test(test_empty),
        cmocka_unit_test(test_padding_boundaries),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
