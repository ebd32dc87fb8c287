/* The exported learner as an AVR's program (avr-gcc, avr-libc; no Arduino core needed). Two builds:
 *
 * -DSOMRL_BOARD: on a board. The hitch potentiometer on ADC0 (Arduino pin A0) and the goal tracker on ADC1
 *   (A1); the steering on PB0 (Arduino pin 8: high steers right, the learner's action 1); the goal bumper on
 *   PD2 (pin 2, to ground: a success). A trial fails when an input reaches either end of its A/D range (the
 *   hitch or the goal past its limit, as the task's failure test reads it). After each trial the program
 *   writes the trial's number, its outcome and the output weights on the serial port (PD1, 9600 baud).
 *
 * otherwise: a mailbox in RAM in place of the sensors and the steering, which the emulator's driver
 *   (simavr_driver.c) writes and reads:
 *   cmd 1: one step, somrl_act on mail_x, its action in mail_action;
 *   cmd 2: the trial's end, somrl_end_trial(mail_success, mail_measure);
 *   cmd 4: somrl_set_weights from the learner's own arrays, which the driver has filled.
 *   The program sets mail_ready once its start-up (which clears its variables' RAM) is done, and clears cmd
 *   when it has answered.
 */
#include <stdint.h>
#include "somrl_learner.h"

#ifdef SOMRL_BOARD
#include <avr/io.h>

#ifndef F_CPU
#define F_CPU 16000000UL
#endif
#define BAUD 9600UL

static const int16_t in_lo[SOMRL_D] = SOMRL_IN_LO, in_hi[SOMRL_D] = SOMRL_IN_HI;

static uint16_t adc_read(uint8_t channel)
{
    ADMUX = (uint8_t)((1u << REFS0) | (channel & 0x07u));  /* AVcc as the reference */
    ADCSRA |= (uint8_t)(1u << ADSC);
    while (ADCSRA & (1u << ADSC)) {
    }
    return ADC;
}

static void serial_byte(uint8_t c)
{
    while (!(UCSR0A & (1u << UDRE0))) {
    }
    UDR0 = c;
}

static void serial_int(int32_t v)
{
    char digits[12];
    uint8_t n = 0;
    uint32_t u = v < 0 ? (uint32_t)(-v) : (uint32_t)v;
    if (v < 0) serial_byte('-');
    do {
        digits[n++] = (char)('0' + u % 10u);
        u /= 10u;
    } while (u != 0);
    while (n > 0) serial_byte((uint8_t)digits[--n]);
}

int main(void)
{
    int16_t x[SOMRL_D];
    uint16_t trial = 0, u;
    uint8_t i, ended, success;
    ADCSRA = (uint8_t)((1u << ADEN) | (1u << ADPS2) | (1u << ADPS1) | (1u << ADPS0));  /* 125 kHz at 16 MHz */
    DDRB |= (uint8_t)(1u << DDB0);
    PORTD |= (uint8_t)(1u << PORTD2);  /* the goal bumper's pull-up */
    UBRR0 = (uint16_t)(F_CPU / (16UL * BAUD) - 1UL);
    UCSR0B = (uint8_t)(1u << TXEN0);
    somrl_init_random(1);
    for (;;) {
        ended = 0;
        success = 0;
        while (!ended) {
            for (i = 0; i < SOMRL_D; i++) {  /* A/D counts onto the system's input range */
                uint16_t a = adc_read(i);
                x[i] = (int16_t)(in_lo[i] + (int16_t)(((int32_t)(in_hi[i] - in_lo[i]) * (int32_t)a) / 1023L));
                if (a == 0 || a == 1023) ended = 1;  /* an input at its end: the trial fails */
            }
            if (!(PIND & (1u << PIND2))) {  /* the bumper touches the goal */
                ended = 1;
                success = 1;
            }
            if (ended) break;
            if (somrl_act(x)) PORTB |= (uint8_t)(1u << PORTB0);
            else PORTB &= (uint8_t)~(1u << PORTB0);
        }
        somrl_end_trial(success, 0);
        trial++;
        serial_int(trial);
        serial_byte(success ? '+' : '-');
        for (u = 0; u < SOMRL_N_UNITS; u++) {
            serial_byte(' ');
            serial_int(somrl_out_w[u]);
        }
        serial_byte('\n');
        /* the robot's program positions the rig for the next trial here (App. B.1) */
    }
}

#else

volatile uint8_t mail_ready;
volatile uint8_t mail_cmd;
volatile int16_t mail_x[SOMRL_D];
volatile int16_t mail_action;
volatile uint8_t mail_success;
volatile int32_t mail_measure;

int main(void)
{
    int16_t x[SOMRL_D];
    uint8_t i, c;
    mail_ready = 1;
    for (;;) {
        while ((c = mail_cmd) == 0) {
        }
        if (c == 1) {
            for (i = 0; i < SOMRL_D; i++) x[i] = mail_x[i];
            mail_action = (int16_t)somrl_act(x);
        } else if (c == 2) {
            somrl_end_trial(mail_success, mail_measure);
        } else if (c == 4) {
            somrl_set_weights(somrl_out_w, &somrl_in_w[0][0]);
        }
        mail_cmd = 0;
    }
}

#endif
