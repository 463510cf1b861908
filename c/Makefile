# The C core of refshaper: `make -C c` builds librefshaper.a (and librefshaper.so for the Python tests).
#
#   make -C c                     the static and shared library, -std=c99 -Wall -Wextra -Werror -pedantic
#   make -C c check               the unit tests and the fuzz corpus (c/tests/)
#   make -C c sanitize            the same under AddressSanitizer + UndefinedBehaviorSanitizer (clang or gcc)
#   make -C c CC=clang            any C99 compiler; O=<dir> puts every build product there
#
# -ffp-contract=off is part of the contract: a * b + c rounded twice, as numba computes it (docs/c.md).
CC ?= cc
O ?= .
SRC = generator.c generator_stream.c stream_rules.c tracker_safety.c tracker_law.c tracker_predictor.c tracker.c \
      tracker_stream.c tracker_bank.c tracker_bank_design.c tracker_band.c
HDR = refshaper.h rs_layout.h rs_internal.h stepping.h elementary.h tracker_kernel.h tracker_safety.h
WARN = -std=c99 -Wall -Wextra -Werror -pedantic -Wshadow -Wvla -Wstrict-prototypes -Wmissing-prototypes \
       -Wconversion -Wno-sign-conversion
NUM = -ffp-contract=off -fno-fast-math
CFLAGS ?= -O2
ALL_CFLAGS = $(WARN) $(NUM) $(CFLAGS)
SAN = -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer

OBJ = $(SRC:%.c=$(O)/%.o)
PIC = $(SRC:%.c=$(O)/%.pic.o)

all: $(O)/librefshaper.a $(O)/librefshaper.so

$(O)/%.o: %.c $(HDR)
	@mkdir -p $(O)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

$(O)/%.pic.o: %.c $(HDR)
	@mkdir -p $(O)
	$(CC) $(ALL_CFLAGS) -fPIC -c $< -o $@

$(O)/librefshaper.a: $(OBJ)
	rm -f $@
	ar rcs $@ $(OBJ)

$(O)/librefshaper.so: $(PIC)
	$(CC) $(CFLAGS) -shared -o $@ $(PIC) -lm

$(O)/unit_tests: tests/unit_tests.c $(O)/librefshaper.a
	$(CC) $(ALL_CFLAGS) -I. $< $(O)/librefshaper.a -lm -o $@

$(O)/fuzz: tests/fuzz.c $(O)/librefshaper.a
	$(CC) $(ALL_CFLAGS) -I. $< $(O)/librefshaper.a -lm -o $@

$(O)/bench: tests/bench.c $(O)/librefshaper.a
	$(CC) $(ALL_CFLAGS) -I. $< $(O)/librefshaper.a -lm -o $@

$(O)/fixed_rate_loop: examples/fixed_rate_loop.c $(O)/librefshaper.a
	$(CC) $(ALL_CFLAGS) -D_POSIX_C_SOURCE=200809L -I. $< $(O)/librefshaper.a -lm -o $@

check: $(O)/unit_tests $(O)/fuzz
	$(O)/unit_tests
	$(O)/fuzz tests/fuzz_corpus.txt

sanitize:
	$(MAKE) O=$(O)/san CFLAGS="$(SAN)" LDFLAGS="$(SAN)" $(O)/san/unit_tests $(O)/san/fuzz
	$(O)/san/unit_tests
	$(O)/san/fuzz tests/fuzz_corpus.txt

clean:
	rm -f $(O)/*.o $(O)/librefshaper.a $(O)/librefshaper.so $(O)/unit_tests $(O)/fuzz $(O)/bench $(O)/fixed_rate_loop
	rm -rf $(O)/san

.PHONY: all check sanitize clean
