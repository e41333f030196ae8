// `speed` naming a state, not a parameter, is reported at the name.

model_dsl::model! {
    pub model Car {
        params { m, Cf, vx }
        speed vy;
        states { vy, r }

        der(r) == -r;
        m * der(vy) == -Cf * vy / vx - m * vx * r;
    }
}

fn main() {}
