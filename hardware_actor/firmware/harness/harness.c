/* Run the real rig firmware ELF on simavr's ATmega328P at 16 MHz and report what it does.
 *
 *   rig_simavr rig_firmware.elf < script
 *
 * Script lines (times in simulated microseconds since power-on, non-decreasing):
 *   send <t_us> <hex bytes>   bytes to the UART RX, one per 8N1 byte time at 115200 baud (86.8 us),
 *                             serialised behind earlier bytes, held back while simavr's RX fifo says XOFF
 *   hang <t_us>               hang the main loop with interrupts still enabled: at the first instruction
 *                             at or after t_us with SREG.I set (main context, not an ISR) jump to
 *                             __stop_program, avr-libc's `rjmp .` (checked in flash before jumping)
 *   end <t_us>                stop the simulation
 * Output lines, in simulated time order:
 *   edge <t_us> <0|1>         PB1 (Arduino D9, the PPM train) changed level; a reset makes it an input
 *                             with PORTB1 = 0, reported as 0
 *   tx <t_us> <byte hex>      the firmware wrote a byte to UDR0
 *   drop <t_us> <byte hex>    a byte arrived while the receiver was off (booting), lost as on the chip
 *   hang <t_us>               the hang took effect
 *   reset <t_us>              the MCU reset (the hardware watchdog: nothing else resets it here)
 *   end <t_us>                the run reached its end time
 */
#include <fcntl.h>
#include <stdarg.h>
#include <gelf.h>
#include <libelf.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "avr_ioport.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"

#define F_CPU 16000000u
#define CYCLES_PER_US (F_CPU / 1000000u)
#define BYTE_CYCLES (F_CPU * 10.0 / 115200.0) /* start + 8 data + stop */
#define UCSR0B 0xC1u                         /* data-space address on the ATmega328P */
#define RXEN0_MASK 0x10u
#define MAX_BYTES 65536
#define MAX_HANGS 16

static avr_t *avr;
static int pb1_level;
static int rx_xoff;

static double now_us(void) { return (double)avr->cycle / CYCLES_PER_US; }

static void die(const char *what) {
    fprintf(stderr, "rig_simavr: %s\n", what);
    exit(2);
}

static void on_pb1(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    (void)param;
    if ((int)(value & 1u) != pb1_level) {
        pb1_level = (int)(value & 1u);
        printf("edge %.4f %d\n", now_us(), pb1_level);
    }
}

static void on_tx(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    (void)param;
    printf("tx %.4f %02x\n", now_us(), value & 0xFFu);
}

static void on_xoff(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    (void)param;
    rx_xoff = value != 0;
}

/* simavr's warnings and errors (a UART overrun) go to stderr: stdout carries only observations. */
static void to_stderr(avr_t *a, const int level, const char *format, va_list ap) {
    if (level <= (a ? a->log : LOG_WARNING)) vfprintf(stderr, format, ap);
}

/* Address of a symbol of any binding (simavr's own table skips local labels such as __stop_program). */
static long elf_symbol(const char *path, const char *name) {
    long addr = -1;
    int fd = open(path, O_RDONLY);
    if (fd < 0 || elf_version(EV_CURRENT) == EV_NONE) return -1;
    Elf *elf = elf_begin(fd, ELF_C_READ, NULL);
    Elf_Scn *scn = NULL;
    while (elf && addr < 0 && (scn = elf_nextscn(elf, scn)) != NULL) {
        GElf_Shdr shdr;
        if (!gelf_getshdr(scn, &shdr) || shdr.sh_type != SHT_SYMTAB) continue;
        Elf_Data *data = elf_getdata(scn, NULL);
        for (size_t i = 0; data && i < shdr.sh_size / shdr.sh_entsize; i++) {
            GElf_Sym sym;
            const char *sym_name;
            if (gelf_getsym(data, (int)i, &sym) && (sym_name = elf_strptr(elf, shdr.sh_link, sym.st_name)) &&
                strcmp(sym_name, name) == 0) {
                addr = (long)sym.st_value;
                break;
            }
        }
    }
    if (elf) elf_end(elf);
    close(fd);
    return addr;
}

int main(int argc, char **argv) {
    static uint8_t bytes[MAX_BYTES];
    static double due[MAX_BYTES]; /* cycle of each byte's start bit, before any XOFF */
    double hangs[MAX_HANGS];
    size_t n_bytes = 0, n_hangs = 0;
    double end_cycle = -1, last_t = 0, wire_free = 0;
    char line[1 << 16];

    if (argc != 2) die("usage: rig_simavr FIRMWARE.elf < script");
    while (fgets(line, sizeof line, stdin)) {
        char verb[8], *rest;
        double t;
        int used;
        if (!strchr(line, '\n') && !feof(stdin)) die("script line too long");
        if (sscanf(line, "%7s %lf%n", verb, &t, &used) != 2) {
            if (sscanf(line, "%7s", verb) == 1) die("bad script line");
            continue; /* blank line */
        }
        if (t < last_t || end_cycle >= 0) die("script times must not decrease, nothing after end");
        last_t = t;
        t *= CYCLES_PER_US;
        rest = line + used;
        if (strcmp(verb, "send") == 0) {
            unsigned value;
            int n;
            while (sscanf(rest, " %2x%n", &value, &n) == 1) {
                if (n_bytes == MAX_BYTES) die("too many bytes");
                due[n_bytes] = t > wire_free ? t : wire_free; /* its start bit; simavr adds the byte time */
                wire_free = due[n_bytes] + BYTE_CYCLES;
                bytes[n_bytes++] = (uint8_t)value;
                rest += n;
            }
        } else if (strcmp(verb, "hang") == 0 && n_hangs < MAX_HANGS) {
            hangs[n_hangs++] = t;
        } else if (strcmp(verb, "end") == 0) {
            end_cycle = t;
        } else {
            die("unknown script verb (send, hang, end) or too many hangs");
        }
    }
    if (end_cycle < 0) die("the script needs an end line");

    avr_global_logger_set(to_stderr);
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[1], &fw) != 0) die("cannot read the firmware ELF");
    long stop_program = elf_symbol(argv[1], "__stop_program");
    avr = avr_make_mcu_by_name("atmega328p");
    if (!avr) die("simavr has no atmega328p");
    avr_init(avr);
    fw.frequency = F_CPU;
    avr_load_firmware(avr, &fw);
    uint32_t uart_flags = 0; /* no usleep() on UCSR0A polls, no line echo of the binary telemetry */
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &uart_flags);
    avr_irq_t *uart = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), 0);
    avr_irq_register_notify(uart + UART_IRQ_OUTPUT, on_tx, NULL);
    avr_irq_register_notify(uart + UART_IRQ_OUT_XOFF, on_xoff, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 1), on_pb1, NULL);
    setvbuf(stdout, NULL, _IOFBF, 1 << 16);

    size_t next_byte = 0, next_hang = 0;
    double last_delivery = -BYTE_CYCLES;
    while ((double)avr->cycle < end_cycle) {
        double now = (double)avr->cycle;
        if (next_byte < n_bytes && !rx_xoff && now >= due[next_byte] && now >= last_delivery + BYTE_CYCLES) {
            if (avr->data[UCSR0B] & RXEN0_MASK) avr_raise_irq(uart + UART_IRQ_INPUT, bytes[next_byte]);
            else printf("drop %.4f %02x\n", now_us(), bytes[next_byte]);
            next_byte++;
            last_delivery = now;
        }
        if (next_hang < n_hangs && now >= hangs[next_hang] && avr->sreg[S_I]) {
            if (stop_program < 0) die("the ELF has no __stop_program symbol");
            if (avr->flash[stop_program] != 0xFF || avr->flash[stop_program + 1] != 0xCF)
                die("__stop_program does not hold `rjmp .` (0xCFFF)");
            avr->pc = (avr_flashaddr_t)stop_program;
            printf("hang %.4f\n", now_us());
            next_hang++;
        }
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) die("the MCU stopped or crashed");
        if (avr->pc == avr->reset_pc) { /* only a reset lands here: the vector table's first jmp leaves it */
            printf("reset %.4f\n", now_us());
            if (pb1_level) printf("edge %.4f 0\n", now_us());
            pb1_level = 0;
            rx_xoff = 0; /* the reset emptied the RX fifo */
        }
    }
    printf("end %.4f\n", now_us());
    return fflush(stdout) == 0 ? 0 : 1;
}
