// Eliminating the unknown `F` leaves the mass matrix [[0]]: the equations determine neither
// `der(x)` nor `F`; reported at the second equation.

model_dsl::model! {
    pub model Redundant {
        states { x }
        unknowns { F }

        der(x) + F == 0;
        F + der(x) == x;
    }
}

fn main() {}
