/* ATmega328P (16 MHz) glue around rig_core: UART RX ring buffer, 1 ms clock on Timer0, PPM train on
 * Timer1 (CTC, 0.5 us ticks) driving PB1 (Arduino D9), telemetry on every valid frame and every 100 ms. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "rig_core.h"

#define BAUD_UBRR 16u /* 115200 baud with U2X at 16 MHz */
#define RX_SIZE 64u
#define TELEMETRY_PERIOD_MS 100u
#define PPM_PIN PB1

static volatile uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_head, rx_tail;
static volatile uint32_t clock_ms;
static volatile uint16_t ppm_active[RIG_SCHEDULE_SLOTS];
static volatile uint16_t ppm_pending[RIG_SCHEDULE_SLOTS];
static volatile uint8_t ppm_pending_ready;
static volatile uint8_t ppm_slot;

ISR(USART_RX_vect) {
    uint8_t next = (uint8_t)((rx_head + 1u) % RX_SIZE);
    uint8_t byte = UDR0;
    if (next != rx_tail) {
        rx_buf[rx_head] = byte;
        rx_head = next;
    }
}

ISR(TIMER0_COMPA_vect) { clock_ms++; }

ISR(TIMER1_COMPA_vect) {
    if (ppm_slot == 0 && ppm_pending_ready) {
        for (uint8_t i = 0; i < RIG_SCHEDULE_SLOTS; i++) ppm_active[i] = ppm_pending[i];
        ppm_pending_ready = 0;
    }
    if (ppm_slot % 2u == 0) PORTB |= (uint8_t)_BV(PPM_PIN);
    else PORTB &= (uint8_t)~_BV(PPM_PIN);
    OCR1A = (uint16_t)(ppm_active[ppm_slot] * 2u - 1u);
    ppm_slot = (uint8_t)((ppm_slot + 1u) % RIG_SCHEDULE_SLOTS);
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
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        for (uint8_t i = 0; i < RIG_SCHEDULE_SLOTS; i++) ppm_pending[i] = slots[i];
        ppm_pending_ready = 1;
    }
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
    DDRB |= _BV(PPM_PIN);
    rig_ppm_schedule(core, (uint16_t *)ppm_active);
    TCCR1A = 0;
    TCCR1B = _BV(WGM12) | _BV(CS11); /* CTC, /8: 0.5 us ticks */
    OCR1A = 1000;
    TIMSK1 = _BV(OCIE1A);
}

int main(void) {
    static rig_core_t core;
    uint8_t frame[RIG_TELEMETRY_LEN];
    rig_init(&core);
    hardware_init(&core);
    sei();
    uint32_t last_report = 0;
    uint8_t was_failsafe = 1;
    for (;;) {
        uint8_t byte;
        uint8_t report = 0;
        while (rx_pop(&byte)) {
            if (rig_feed(&core, byte, now_ms())) {
                publish_schedule(&core);
                report = 1;
            }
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
