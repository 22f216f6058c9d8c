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
#define RIG_TELEMETRY_PAYLOAD 13u /* 4 x uint16 applied PPM, uint8 flags, uint16 rejected, uint16 refused */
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

#define RIG_FLAG_FAILSAFE 0x01u   /* outputs at the failsafe pose, latched until a re-arm frame */
#define RIG_FLAG_EVER_VALID 0x02u /* a frame was applied since boot */
#define RIG_FLAG_WDT_RESET 0x04u  /* the MCU booted from a hardware-watchdog reset (a hung main loop) */

/* What rig_feed did with a byte. */
#define RIG_FEED_NONE 0u    /* no complete valid frame yet */
#define RIG_FEED_APPLIED 1u /* a command frame was applied to the outputs */
#define RIG_FEED_REFUSED 2u /* a valid frame was not applied: latched failsafe, or an old sequence number */

typedef struct {
    uint8_t buf[RIG_COMMAND_LEN];
    uint8_t len;
    uint16_t channels[RIG_CHANNELS];
    uint16_t last_seq;
    uint16_t rejected; /* malformed frames: bad type, CRC or PPM range */
    uint16_t refused;  /* valid frames not applied: latched failsafe (not the re-arm pose) or an old seq */
    uint32_t last_valid_ms;
    uint8_t flags;
} rig_core_t;

uint16_t rig_crc16(const uint8_t *data, uint8_t len);
void rig_init(rig_core_t *core);
/* Feed one received byte at time now_ms; returns RIG_FEED_NONE, RIG_FEED_APPLIED or RIG_FEED_REFUSED.
 * A frame applies when its seq is newer than the last applied one (wrap-aware) and the outputs are armed.
 * In failsafe only the re-arm frame applies: a command at exactly the failsafe pose (any seq), so the
 * laptop leaves failsafe from idle and ramps up through its own slew limits. */
uint8_t rig_feed(rig_core_t *core, uint8_t byte, uint32_t now_ms);
/* Feed len bytes at time now_ms; returns how many command frames they applied. */
uint16_t rig_feed_bytes(rig_core_t *core, const uint8_t *data, uint16_t len, uint32_t now_ms);
/* Enter failsafe (latched) when no frame was applied for RIG_WATCHDOG_MS; returns 1 while in failsafe. */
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
uint16_t rig_refused(const rig_core_t *core);
uint16_t rig_core_size(void);

#endif
