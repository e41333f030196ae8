/* The ESTM's right-hand side from C, with the C that `codegen -- c` writes. From the repository root:
 *   cargo run -p codegen -- c models/estm.ctc --out out --params models/estm.toml
 *   cc -std=c99 -O2 -Iout docs/examples/c/estm_demo.c out/estm.c -lm -o estm_demo && ./estm_demo */
#include <stdio.h>
#include "estm.h"

int main(void)
{
    estm_params p = estm_default_params();  /* models/estm.toml */
    const double x[ESTM_N] = {0.1, 0.0, 0.02, 0.0, 0.0, 0.05, 0.0, 0.0};
    const double u[ESTM_NU] = {0.0};  /* steering-wheel angle delta_H [rad] */
    double xdot[ESTM_N];
    int bad;
    p.vx = 25.0;  /* forward speed [m/s] */
    if ((bad = estm_validate(&p)) != 0) {
        fprintf(stderr, "%s\n", estm_require_message(bad));
        return 2;
    }
    estm_rhs(x, u, &p, xdot);
    for (int i = 0; i < ESTM_N; ++i) {
        printf("d%s/dt = %.17g\n", estm_state_names[i], xdot[i]);
    }
    return 0;
}
