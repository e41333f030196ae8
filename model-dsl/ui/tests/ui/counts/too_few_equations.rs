// Fewer equations than states plus unknowns is reported at the model's name, with the number of
// equations, states and unknowns.

model_dsl::model! {
    pub model Hitched {
        params { m1, m2, k }
        states { x1, v1, x2, v2 }
        unknowns { F }

        der(x1) == v1;
        der(x2) == v2;
        m1 * der(v1) == -k * x1 - F;
    }
}

fn main() {}
