// An output declared twice is reported at the second declaration's name.

model_dsl::model! {
    pub model Car {
        params { m, vx }
        states { vy, r }
        output ay = der(vy) + vx * r;
        output ay = der(vy);

        der(r) == -r;
        m * der(vy) == -m * vx * r;
    }
}

fn main() {}
