// An unknown multiplied by itself (`Fyh * Fyh`) is reported at the second factor.

model_dsl::model! {
    pub model Hitched {
        params { m1, m2, k }
        states { y, vy }
        unknowns { Fyh }

        der(y) == vy;
        m1 * der(vy) == -k * y - Fyh;
        m2 * der(vy) == Fyh * Fyh;
    }
}

fn main() {}
