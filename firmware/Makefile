# The replay program (examples/c/replay.c) against the firmware C library, for the host, for
# the emulated Cortex-M4F board and for the emulated Cortex-M7 with its double-precision FPU
# (docs/firmware.md). `make` builds all three into OUT.
ROOT := $(abspath ..)
OUT ?= $(ROOT)/target/firmware-c
INCLUDE := $(ROOT)/laws-c/include
HOST_LIB := $(ROOT)/target/firmware/libsmc_laws_c.a
M4_LIB := $(ROOT)/target/thumbv7em-none-eabihf/firmware/libsmc_laws_c.a
M7_LIB := $(ROOT)/target/firmware-m7/thumbv7em-none-eabihf/firmware/libsmc_laws_c.a
CFLAGS := -std=c99 -O2 -Wall -Wextra -Werror -I$(INCLUDE)
M4 := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -DSMC_BOARD
M7 := -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard -DSMC_BOARD
BOARD_LD := --specs=rdimon.specs -ffunction-sections -fdata-sections -Wl,--gc-sections \
  -Wl,--no-warn-rwx-segments -Wl,--no-warn-execstack -Wl,-T,mps2.ld

all: $(OUT)/replay-host $(OUT)/replay-m4.elf $(OUT)/replay-m7.elf

$(OUT)/replay-host: $(ROOT)/examples/c/replay.c $(HOST_LIB) $(INCLUDE)/smc_laws.h
	mkdir -p $(OUT)
	cc $(CFLAGS) -o $@ $< $(HOST_LIB) -lm -lpthread -ldl

# --gc-sections: only what replay.c reaches of the library is linked (the size table).
$(OUT)/replay-m4.elf: $(ROOT)/examples/c/replay.c startup.c mps2.ld $(M4_LIB) $(INCLUDE)/smc_laws.h
	mkdir -p $(OUT)
	arm-none-eabi-gcc $(CFLAGS) $(M4) $(BOARD_LD) -Wl,-Map,$(OUT)/replay-m4.map -o $@ \
	  $(ROOT)/examples/c/replay.c startup.c $(M4_LIB)

$(OUT)/replay-m7.elf: $(ROOT)/examples/c/replay.c startup.c mps2.ld $(M7_LIB) $(INCLUDE)/smc_laws.h
	mkdir -p $(OUT)
	arm-none-eabi-gcc $(CFLAGS) $(M7) $(BOARD_LD) -Wl,-Map,$(OUT)/replay-m7.map -o $@ \
	  $(ROOT)/examples/c/replay.c startup.c $(M7_LIB)

.PHONY: all
