// `speed` naming an undeclared name (the user forgot `V` in `params`) is reported at the name.

model_dsl::model! {
    pub model Car {
        params { m, Cf }
        speed V;
        states { vy, r }

        der(r) == -r;
        m * der(vy) == -Cf * vy - m * r;
    }
}

fn main() {}
