// An unknown that appears in no equation is reported at its declaration.

model_dsl::model! {
    pub model Hitched {
        params { m1, m2, k }
        states { x1, v1 }
        unknowns { F }

        der(x1) == v1;
        m1 * der(v1) == -k * x1;
        m2 * der(v1) == -k * x1;
    }
}

fn main() {}
