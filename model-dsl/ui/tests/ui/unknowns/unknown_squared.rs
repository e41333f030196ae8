// An unknown raised to a power (`Fyh^2`) is reported at the unknown: it must enter linearly.

model_dsl::model! {
    pub model Hitched {
        params { m1, m2, k }
        states { y, vy }
        unknowns { Fyh }

        der(y) == vy;
        m1 * der(vy) == -k * y - Fyh;
        m2 * der(vy) == Fyh^2;
    }
}

fn main() {}
