// An output naming something undeclared (`vY` for the state `vy`) is reported at the name,
// with "did you mean `vy`?".

model_dsl::model! {
    pub model Car {
        params { m, vx }
        states { vy, r }
        output ay = der(vY) + vx * r;

        der(r) == -r;
        m * der(vy) == -m * vx * r;
    }
}

fn main() {}
