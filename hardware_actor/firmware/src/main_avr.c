/* ATmega328P (16 MHz) glue around rig_core: UART RX ring buffer, 1 ms clock on Timer0, PPM train on
 * Timer1 (CTC, 0.5 us ticks) whose compare-output unit drives OC1A = PB1 (Arduino D9) in hardware,
 * telemetry on every valid frame and every 50 ms.
 * The hardware watchdog is on from boot and fed only by the main loop: if the loop hangs (the PPM
 * interrupt would otherwise keep emitting the last command), the MCU resets into the failsafe pose. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>
#include <util/atomic.h>

#include "rig_core.h"

#define BAUD_UBRR 16u /* 115200 baud with U2X at 16 MHz */
#define RX_SIZE 64u
#define TELEMETRY_PERIOD_MS 50u
#define PPM_PIN PB1                                  /* OC1A */
#define PPM_SET_AT_MATCH (_BV(COM1A1) | _BV(COM1A0)) /* TCCR1A, WGM11:10 = 0: OC1A high at the next match */
#define PPM_CLEAR_AT_MATCH _BV(COM1A1)               /* OC1A low at the next match */

static volatile uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_head, rx_tail;
static volatile uint32_t clock_ms;
static volatile uint16_t ppm_active[RIG_SCHEDULE_SLOTS];
static volatile uint16_t ppm_pending[RIG_SCHEDULE_SLOTS];
static volatile uint8_t ppm_pending_ready;
static volatile uint8_t ppm_slot;
uint8_t reset_cause __attribute__((section(".noinit")));

/* Runs before main (and before the C runtime clears memory): after a watchdog reset the watchdog stays
 * on at its shortest period, so keep the reset cause and switch it off until main sets it up. */
void save_reset_cause(void) __attribute__((naked, used, section(".init3")));
void save_reset_cause(void) {
    reset_cause = MCUSR;
    MCUSR = 0;
    wdt_disable();
}

ISR(USART_RX_vect) {
    uint8_t next = (uint8_t)((rx_head + 1u) % RX_SIZE);
    uint8_t byte = UDR0;
    if (next != rx_tail) {
        rx_buf[rx_head] = byte;
        rx_head = next;
    }
}

ISR(TIMER0_COMPA_vect) { clock_ms++; }

/* Runs at the compare match that starts slot ppm_slot (even slots are pulses: OC1A high, odd ones gaps: low).
 * The hardware has already driven OC1A at that match, as the previous call's COM1A1:0 said, and TCNT1 has
 * restarted from 0, so interrupt latency (other ISRs, cli sections) moves no edge: this only has to set
 * the slot's length and the level for the match that ends it before TCNT1 gets there (>= 300 us). */
ISR(TIMER1_COMPA_vect) {
    if (ppm_slot == 0 && ppm_pending_ready) {
        for (uint8_t i = 0; i < RIG_SCHEDULE_SLOTS; i++) ppm_active[i] = ppm_pending[i];
        ppm_pending_ready = 0;
    }
    OCR1A = (uint16_t)(ppm_active[ppm_slot] * 2u - 1u);
    ppm_slot = (uint8_t)((ppm_slot + 1u) % RIG_SCHEDULE_SLOTS);
    TCCR1A = ppm_slot % 2u == 0 ? PPM_SET_AT_MATCH : PPM_CLEAR_AT_MATCH;
}

static uint32_t now_ms(void) {
    uint32_t t;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { t = clock_ms; }
    return t;
}

static uint8_t rx_pop(uint8_t *byte) {
    uint8_t got = 0;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        if (rx_tail != rx_head) {
            *byte = rx_buf[rx_tail];
            rx_tail = (uint8_t)((rx_tail + 1u) % RX_SIZE);
            got = 1;
        }
    }
    return got;
}

static void uart_write(const uint8_t *data, uint8_t len) {
    for (uint8_t i = 0; i < len; i++) {
        while (!(UCSR0A & _BV(UDRE0))) {
        }
        UDR0 = data[i];
    }
}

static void publish_schedule(const rig_core_t *core) {
    uint16_t slots[RIG_SCHEDULE_SLOTS];
    rig_ppm_schedule(core, slots);
    /* no cli needed: the ISR leaves ppm_pending alone while ppm_pending_ready is 0, and a frame that
     * starts during the copy keeps the previous schedule */
    ppm_pending_ready = 0;
    for (uint8_t i = 0; i < RIG_SCHEDULE_SLOTS; i++) ppm_pending[i] = slots[i];
    ppm_pending_ready = 1;
}

static void hardware_init(const rig_core_t *core) {
    UCSR0A = _BV(U2X0);
    UBRR0 = BAUD_UBRR;
    UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
    TCCR0A = _BV(WGM01);
    TCCR0B = _BV(CS01) | _BV(CS00); /* /64: 4 us ticks */
    OCR0A = 249;                      /* 1 ms */
    TIMSK0 = _BV(OCIE0A);
    DDRB |= _BV(PPM_PIN); /* OC1A drives the pin only while it is an output; OC1A is 0 from reset */
    rig_ppm_schedule(core, (uint16_t *)ppm_active);
    OCR1A = 1000;              /* before the clock starts: a TOP of 0 would match at once */
    TCCR1A = PPM_SET_AT_MATCH; /* the first match, 0.5 ms from now, starts slot 0's pulse */
    TIMSK1 = _BV(OCIE1A);
    TCCR1B = _BV(WGM12) | _BV(CS11); /* CTC (TOP = OCR1A), /8: 0.5 us ticks */
}

int main(void) {
    static rig_core_t core;
    uint8_t frame[RIG_TELEMETRY_LEN];
    rig_init(&core);
    if (reset_cause & _BV(WDRF)) core.flags |= RIG_FLAG_WDT_RESET;
    hardware_init(&core);
    wdt_enable(WDTO_60MS);
    sei();
    uint32_t last_report = 0;
    uint8_t was_failsafe = 1;
    for (;;) {
        wdt_reset();
        uint8_t byte;
        uint8_t report = 0;
        while (rx_pop(&byte)) {
            uint8_t fed = rig_feed(&core, byte, now_ms());
            if (fed == RIG_FEED_APPLIED) publish_schedule(&core);
            if (fed != RIG_FEED_NONE) report = 1;
        }
        uint32_t t = now_ms();
        uint8_t failsafe = rig_tick(&core, t);
        if (failsafe && !was_failsafe) publish_schedule(&core);
        if (failsafe != was_failsafe || (uint32_t)(t - last_report) >= TELEMETRY_PERIOD_MS) report = 1;
        was_failsafe = failsafe;
        if (report) {
            uart_write(frame, rig_telemetry(&core, frame));
            last_report = t;
        }
    }
}
