// An output with the name of a state is reported at the output's name, with the fix.

model_dsl::model! {
    pub model Car {
        params { m, vx }
        states { vy, r }
        output r = der(vy) + vx * r;

        der(r) == -r;
        m * der(vy) == -m * vx * r;
    }
}

fn main() {}
