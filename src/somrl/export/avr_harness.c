/* The exported learner on an AVR, as a robot's program would run it, with a mailbox in RAM in place of the
 * robot's A/D inputs and steering output (docs/robot.md shows the sketch a board runs). The emulator's driver
 * (simavr_driver.c) writes the inputs and the command, and reads the answer:
 *   cmd 1: one step, somrl_act on mail_x, its action in mail_action;
 *   cmd 2: the trial's end, somrl_end_trial(mail_success, mail_measure);
 *   cmd 4: somrl_set_weights from the learner's own arrays, which the driver has filled.
 * The firmware sets mail_ready once its start-up (which clears the RAM of its variables) is done, and clears
 * cmd when it has answered. */
#include <stdint.h>
#include "somrl_learner.h"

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
