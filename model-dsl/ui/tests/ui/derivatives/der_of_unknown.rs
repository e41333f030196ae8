// `der()` of an unknown (solved for algebraically, so it has no derivative) is reported at the
// argument.

model_dsl::model! {
    pub model Hitched {
        params { m1, m2, k }
        states { y, vy }
        unknowns { F }

        der(y) == vy;
        m1 * der(vy) == -k * y - F;
        m2 * der(vy) == F + der(F);
    }
}

fn main() {}
