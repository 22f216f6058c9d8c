/* Pure C core of the rig firmware: frame parser, CRC-16, watchdog/failsafe, PPM schedule, telemetry.
 * No AVR headers: the same file is built with avr-gcc for the ATmega328P and with host gcc as a
 * shared library that the Python tests drive through ctypes. */
#ifndef RIG_CORE_H
#define RIG_CORE_H

#include <stdint.h>

#define RIG_SYNC0 0xA5u
#define RIG_SYNC1 0x5Au
#define RIG_TYPE_COMMAND 0x01u
#define RIG_TYPE_TELEMETRY 0x81u
#define RIG_CHANNELS 4u
#define RIG_COMMAND_PAYLOAD 8u   /* 4 x uint16 PPM */
#define RIG_TELEMETRY_PAYLOAD 11u /* 4 x uint16 applied PPM, uint8 flags, uint16 rejected */
#define RIG_HEADER_LEN 5u        /* sync0 sync1 type seq_lo seq_hi */
#define RIG_COMMAND_LEN (RIG_HEADER_LEN + RIG_COMMAND_PAYLOAD + 2u)
#define RIG_TELEMETRY_LEN (RIG_HEADER_LEN + RIG_TELEMETRY_PAYLOAD + 2u)

#define RIG_PPM_MIN 1100u
#define RIG_PPM_MAX 1900u
#define RIG_MOTOR_IDLE 1100u
#define RIG_SERVO_NEUTRAL 1500u
#define RIG_WATCHDOG_MS 300u
#define RIG_PPM_FRAME_US 22500u
#define RIG_PPM_PULSE_US 300u
#define RIG_SCHEDULE_SLOTS (2u * (RIG_CHANNELS + 1u))

#define RIG_FLAG_FAILSAFE 0x01u
#define RIG_FLAG_EVER_VALID 0x02u

typedef struct {
    uint8_t buf[RIG_COMMAND_LEN];
    uint8_t len;
    uint16_t channels[RIG_CHANNELS];
    uint16_t last_seq;
    uint16_t rejected;
    uint32_t last_valid_ms;
    uint8_t flags;
} rig_core_t;

uint16_t rig_crc16(const uint8_t *data, uint8_t len);
void rig_init(rig_core_t *core);
/* Feed one received byte at time now_ms; returns 1 when it completed a valid command frame. */
uint8_t rig_feed(rig_core_t *core, uint8_t byte, uint32_t now_ms);
/* Feed len bytes at time now_ms; returns how many valid command frames they completed. */
uint16_t rig_feed_bytes(rig_core_t *core, const uint8_t *data, uint16_t len, uint32_t now_ms);
/* Enter failsafe when no valid frame arrived for RIG_WATCHDOG_MS; returns 1 while in failsafe. */
uint8_t rig_tick(rig_core_t *core, uint32_t now_ms);
/* Write the telemetry frame into out (RIG_TELEMETRY_LEN bytes); returns its length. */
uint8_t rig_telemetry(const rig_core_t *core, uint8_t *out);
/* Fill slots with the PPM train durations in us: (pulse, gap) per channel, then pulse and sync gap. */
void rig_ppm_schedule(const rig_core_t *core, uint16_t *slots);
/* Accessors for the ctypes bindings (avoid mirroring the struct layout in Python). */
uint16_t rig_channel(const rig_core_t *core, uint8_t index);
uint8_t rig_flags(const rig_core_t *core);
uint16_t rig_last_seq(const rig_core_t *core);
uint16_t rig_rejected(const rig_core_t *core);
uint16_t rig_core_size(void);

#endif
