/* somrl's host driver for the exported learner on an emulated AVR (simavr): the chip runs the learner
 * (somrl_harness.c: a mailbox in RAM), this program plays the part of the robot's sensors and its trial
 * ends, reading a trace and writing what the chip answered.
 *
 *   somrl_simavr FIRMWARE.elf MCU HZ ADDRESSES < trace > answers
 *
 * ADDRESSES: ready,cmd,x,action,success,measure,out_w,in_w,baseline,end,n_out,n_in,n_base (data-space
 * addresses from avr-nm; end: the end of the program's data, _end; sizes in int16 words). Trace lines:
 * "w W1 W2 ..." and "i I1 I2 ..." (the initial output and input weights, set with cmd 4 after the "i"
 * line), "a X1 X2 ..." (one step: the inputs, in the system's units), "e SUCCESS MEASURE" (the trial's
 * end). Answers: "a ACTION CYCLES" per step; per trial end "e CYCLES" then "w ..." (the output weights),
 * "i ..." (the input weights), "b ..." (the critic's baseline words); last, "s STACK" (the deepest the
 * stack went, in bytes, from RAM painted before the start). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>
#include "simavr/sim_avr.h"
#include "simavr/sim_elf.h"

static avr_t *avr;
static unsigned a_ready, a_cmd, a_x, a_action, a_success, a_measure, a_out, a_in, a_base, a_end, n_out, n_in, n_base;

static void put16(unsigned at, int16_t v) { avr->data[at] = (uint8_t)(v & 0xff); avr->data[at + 1] = (uint8_t)((v >> 8) & 0xff); }
static int16_t get16(unsigned at) { return (int16_t)(avr->data[at] | (avr->data[at + 1] << 8)); }

static unsigned long long run_until_idle(void) {
    /* the chip clears cmd when it has answered; a cycle budget guards against a hung firmware */
    avr_cycle_count_t start = avr->cycle;
    while (avr->data[a_cmd] != 0) {
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) { fprintf(stderr, "simavr: the chip stopped (%d)\n", state); exit(3); }
        if (avr->cycle - start > 400000000ULL) { fprintf(stderr, "simavr: no answer in 4e8 cycles\n"); exit(3); }
    }
    return (unsigned long long)(avr->cycle - start);
}

int main(int argc, char **argv) {
    if (argc != 5) { fprintf(stderr, "usage: %s FIRMWARE.elf MCU HZ ADDRESSES\n", argv[0]); return 2; }
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[1], &fw) != 0) { fprintf(stderr, "simavr: cannot read %s\n", argv[1]); return 2; }
    avr = avr_make_mcu_by_name(argv[2]);
    if (!avr) { fprintf(stderr, "simavr: unknown chip %s\n", argv[2]); return 2; }
    avr_init(avr);
    avr->frequency = (uint32_t)strtoul(argv[3], NULL, 10);
    avr->log = 0;
    avr_load_firmware(avr, &fw);
    if (sscanf(argv[4], "%u,%u,%u,%u,%u,%u,%u,%u,%u,%u,%u,%u,%u", &a_ready, &a_cmd, &a_x, &a_action, &a_success, &a_measure,
               &a_out, &a_in, &a_base, &a_end, &n_out, &n_in, &n_base) != 13) {
        fprintf(stderr, "simavr: bad addresses\n");
        return 2;
    }
    unsigned ramend = avr->ramend;
    /* paint the free RAM above the program's data, to find the stack's depth at the end */
    for (unsigned at = a_end; at <= ramend; at++) avr->data[at] = 0xa5;
    /* the start-up code clears the program's variables; the firmware says when it is done */
    while (avr->data[a_ready] == 0) {
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed || avr->cycle > 100000000ULL) {
            fprintf(stderr, "simavr: the firmware did not start\n");
            return 3;
        }
    }
    static char line[65536];
    while (fgets(line, sizeof line, stdin)) {
        if (line[0] == 'w' || line[0] == 'i') {  /* initial weights, into the learner's own arrays */
            unsigned at = line[0] == 'w' ? a_out : a_in, k = 0;
            char *p = line + 1, *end;
            for (;;) {
                long v = strtol(p, &end, 10);
                if (end == p) break;
                put16(at + 2u * k++, (int16_t)v);
                p = end;
            }
            if (line[0] == 'i') {
                avr->data[a_cmd] = 4;
                run_until_idle();
            }
            continue;
        }
        if (line[0] == 'a') {
            char *p = line + 1;
            int k = 0;
            for (;;) {
                char *end;
                long v = strtol(p, &end, 10);
                if (end == p) break;
                put16(a_x + 2u * (unsigned)k, (int16_t)v);
                k++;
                p = end;
            }
            avr->data[a_cmd] = 1;
            unsigned long long c = run_until_idle();
            printf("a %d %llu\n", (int)get16(a_action), c);
        } else if (line[0] == 'e') {
            int ok = 0;
            long m = 0;
            sscanf(line + 1, "%d %ld", &ok, &m);
            avr->data[a_success] = (uint8_t)ok;
            avr->data[a_measure] = (uint8_t)(m & 0xff);
            avr->data[a_measure + 1] = (uint8_t)((m >> 8) & 0xff);
            avr->data[a_measure + 2] = (uint8_t)((m >> 16) & 0xff);
            avr->data[a_measure + 3] = (uint8_t)((m >> 24) & 0xff);
            avr->data[a_cmd] = 2;
            unsigned long long c = run_until_idle();
            printf("e %llu\nw", c);
            for (unsigned i = 0; i < n_out; i++) printf(" %d", (int)get16(a_out + 2 * i));
            printf("\ni");
            for (unsigned i = 0; i < n_in; i++) printf(" %d", (int)get16(a_in + 2 * i));
            printf("\nb");
            for (unsigned i = 0; i < n_base; i++) printf(" %d", (int)get16(a_base + 2 * i));
            printf("\n");
        }
    }
    unsigned lowest = ramend + 1;
    for (unsigned at = a_end; at <= ramend; at++)
        if (avr->data[at] != 0xa5) { lowest = at; break; }
    printf("s %u\n", ramend + 1 - lowest);
    return 0;
}
