/* Pure C core of the rig firmware (see rig_core.h). */
#include "rig_core.h"

#ifndef RIG_FAILSAFE_PPM
/* direct channel map: ch1, ch2 motors (idle), ch3, ch4 servos (neutral) */
#define RIG_FAILSAFE_PPM {RIG_MOTOR_IDLE, RIG_MOTOR_IDLE, RIG_SERVO_NEUTRAL, RIG_SERVO_NEUTRAL}
#endif

static const uint16_t failsafe_ppm[RIG_CHANNELS] = RIG_FAILSAFE_PPM;

static uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }

static void put_u16(uint8_t *p, uint16_t v) {
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

uint16_t rig_crc16(const uint8_t *data, uint8_t len) {
    /* CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final xor */
    uint16_t crc = 0xFFFFu;
    for (uint8_t i = 0; i < len; i++) {
        crc ^= (uint16_t)data[i] << 8;
        for (uint8_t b = 0; b < 8; b++) {
            crc = (crc & 0x8000u) ? (uint16_t)((crc << 1) ^ 0x1021u) : (uint16_t)(crc << 1);
        }
    }
    return crc;
}

static void apply_failsafe(rig_core_t *core) {
    for (uint8_t i = 0; i < RIG_CHANNELS; i++) core->channels[i] = failsafe_ppm[i];
    core->flags |= RIG_FLAG_FAILSAFE;
}

void rig_init(rig_core_t *core) {
    core->len = 0;
    core->last_seq = 0;
    core->rejected = 0;
    core->refused = 0;
    core->last_valid_ms = 0;
    core->flags = 0;
    apply_failsafe(core);
}

/* Append one byte to the frame buffer; returns 1 when a whole frame is buffered. */
static uint8_t accept_byte(rig_core_t *core, uint8_t byte) {
    if (core->len == 0) {
        if (byte == RIG_SYNC0) core->buf[core->len++] = byte;
        return 0;
    }
    if (core->len == 1) {
        if (byte == RIG_SYNC1) core->buf[core->len++] = byte;
        else if (byte != RIG_SYNC0) core->len = 0;
        return 0;
    }
    if (core->len == 2 && byte != RIG_TYPE_COMMAND) {
        core->rejected++;
        core->len = (byte == RIG_SYNC0) ? 1 : 0;
        return 0;
    }
    core->buf[core->len++] = byte;
    return core->len == RIG_COMMAND_LEN;
}

static uint8_t frame_is_valid(const rig_core_t *core) {
    const uint8_t body = RIG_COMMAND_LEN - 4u; /* type, seq, payload */
    if (rig_crc16(core->buf + 2, body) != get_u16(core->buf + 2 + body)) return 0;
    for (uint8_t i = 0; i < RIG_CHANNELS; i++) {
        uint16_t v = get_u16(core->buf + RIG_HEADER_LEN + 2u * i);
        if (v < RIG_PPM_MIN || v > RIG_PPM_MAX) return 0;
    }
    return 1;
}

static uint8_t is_rearm(const rig_core_t *core) {
    for (uint8_t i = 0; i < RIG_CHANNELS; i++) {
        if (get_u16(core->buf + RIG_HEADER_LEN + 2u * i) != failsafe_ppm[i]) return 0;
    }
    return 1;
}

/* Apply the buffered (valid) frame unless the latch or its sequence number forbids it. */
static uint8_t apply_frame(rig_core_t *core, uint32_t now_ms) {
    uint16_t seq = get_u16(core->buf + 3);
    uint16_t ahead = (uint16_t)(seq - core->last_seq); /* 1..0x7FFF: newer, wrap-aware */
    uint8_t allowed = (core->flags & RIG_FLAG_FAILSAFE) ? is_rearm(core) : (ahead != 0u && ahead < 0x8000u);
    if (!allowed) {
        core->refused++;
        return RIG_FEED_REFUSED;
    }
    for (uint8_t i = 0; i < RIG_CHANNELS; i++) core->channels[i] = get_u16(core->buf + RIG_HEADER_LEN + 2u * i);
    core->last_seq = seq;
    core->last_valid_ms = now_ms;
    core->flags = (uint8_t)((core->flags & ~RIG_FLAG_FAILSAFE) | RIG_FLAG_EVER_VALID);
    return RIG_FEED_APPLIED;
}

uint8_t rig_feed(rig_core_t *core, uint8_t byte, uint32_t now_ms) {
    if (!accept_byte(core, byte)) return RIG_FEED_NONE;
    if (frame_is_valid(core)) {
        core->len = 0;
        return apply_frame(core, now_ms);
    }
    /* bad frame: count it, then rescan the buffered bytes after the first sync byte */
    core->rejected++;
    uint8_t rest[RIG_COMMAND_LEN];
    uint8_t n = (uint8_t)(core->len - 1u);
    for (uint8_t i = 0; i < n; i++) rest[i] = core->buf[i + 1u];
    core->len = 0;
    uint8_t result = RIG_FEED_NONE;
    for (uint8_t i = 0; i < n; i++) {
        uint8_t r = rig_feed(core, rest[i], now_ms);
        if (r != RIG_FEED_NONE) result = r;
    }
    return result;
}

uint16_t rig_feed_bytes(rig_core_t *core, const uint8_t *data, uint16_t len, uint32_t now_ms) {
    uint16_t applied = 0;
    for (uint16_t i = 0; i < len; i++) {
        if (rig_feed(core, data[i], now_ms) == RIG_FEED_APPLIED) applied++;
    }
    return applied;
}

uint8_t rig_tick(rig_core_t *core, uint32_t now_ms) {
    uint8_t expired = (uint32_t)(now_ms - core->last_valid_ms) >= RIG_WATCHDOG_MS;
    if (expired) apply_failsafe(core);
    return (core->flags & RIG_FLAG_FAILSAFE) ? 1u : 0u;
}

uint8_t rig_telemetry(const rig_core_t *core, uint8_t *out) {
    out[0] = RIG_SYNC0;
    out[1] = RIG_SYNC1;
    out[2] = RIG_TYPE_TELEMETRY;
    put_u16(out + 3, core->last_seq);
    for (uint8_t i = 0; i < RIG_CHANNELS; i++) put_u16(out + RIG_HEADER_LEN + 2u * i, core->channels[i]);
    out[RIG_HEADER_LEN + 8u] = core->flags;
    put_u16(out + RIG_HEADER_LEN + 9u, core->rejected);
    put_u16(out + RIG_HEADER_LEN + 11u, core->refused);
    put_u16(out + RIG_TELEMETRY_LEN - 2u, rig_crc16(out + 2, RIG_TELEMETRY_LEN - 4u));
    return RIG_TELEMETRY_LEN;
}

void rig_ppm_schedule(const rig_core_t *core, uint16_t *slots) {
    uint16_t used = 0;
    for (uint8_t i = 0; i < RIG_CHANNELS; i++) {
        slots[2u * i] = RIG_PPM_PULSE_US;
        slots[2u * i + 1u] = (uint16_t)(core->channels[i] - RIG_PPM_PULSE_US);
        used = (uint16_t)(used + core->channels[i]);
    }
    slots[2u * RIG_CHANNELS] = RIG_PPM_PULSE_US;
    slots[2u * RIG_CHANNELS + 1u] = (uint16_t)(RIG_PPM_FRAME_US - used - RIG_PPM_PULSE_US);
}

uint16_t rig_channel(const rig_core_t *core, uint8_t index) { return core->channels[index % RIG_CHANNELS]; }
uint8_t rig_flags(const rig_core_t *core) { return core->flags; }
uint16_t rig_last_seq(const rig_core_t *core) { return core->last_seq; }
uint16_t rig_rejected(const rig_core_t *core) { return core->rejected; }
uint16_t rig_refused(const rig_core_t *core) { return core->refused; }
uint16_t rig_core_size(void) { return (uint16_t)sizeof(rig_core_t); }
