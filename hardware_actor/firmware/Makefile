# Build the rig firmware for the ATmega328P (avr-gcc) and the same pure core as a host shared library.
#   make            -> $(BUILD)/rig_firmware.elf, .hex and the size report
#   make host       -> $(BUILD)/librigcore.so (gcc), loaded by hardware_actor.firmware.host via ctypes
#   make simavr     -> $(BUILD)/rig_simavr (gcc, libsimavr, libelf) and the ELF it runs (firmware/simavr.py)
BUILD ?= build
MCU ?= atmega328p
F_CPU ?= 16000000UL
AVR_CC ?= avr-gcc
AVR_OBJCOPY ?= avr-objcopy
AVR_SIZE ?= avr-size
HOST_CC ?= gcc
EXTRA_CFLAGS ?=
WARN = -Wall -Wextra -Werror -std=c99 $(EXTRA_CFLAGS)
CORE = src/rig_core.c src/rig_core.h

.PHONY: all avr host simavr clean
all: avr
avr: $(BUILD)/rig_firmware.hex
host: $(BUILD)/librigcore.so
simavr: $(BUILD)/rig_simavr $(BUILD)/rig_firmware.elf

$(BUILD):
	mkdir -p $(BUILD)

$(BUILD)/rig_firmware.elf: src/main_avr.c $(CORE) | $(BUILD)
	$(AVR_CC) $(WARN) -mmcu=$(MCU) -DF_CPU=$(F_CPU) -Os -o $@ src/main_avr.c src/rig_core.c
	$(AVR_SIZE) $@

$(BUILD)/rig_firmware.hex: $(BUILD)/rig_firmware.elf
	$(AVR_OBJCOPY) -O ihex -R .eeprom $< $@

$(BUILD)/librigcore.so: $(CORE) | $(BUILD)
	$(HOST_CC) $(WARN) -O2 -fPIC -shared -o $@ src/rig_core.c

$(BUILD)/rig_simavr: harness/harness.c | $(BUILD)
	$(HOST_CC) -Wall -Wextra -Werror -std=gnu99 -O2 $(shell pkg-config --cflags simavr) -o $@ $< \
		$(shell pkg-config --libs simavr) -lelf

clean:
	rm -rf $(BUILD)
