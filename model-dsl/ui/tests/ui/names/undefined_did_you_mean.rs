// An undefined name close to a declared one (`vX` for the parameter `vx`) is reported at its
// use, with "did you mean `vx`?".

model_dsl::model! {
    pub model Car {
        params { m, Cf, vx }
        speed vx;
        states { vy, r }

        der(r) == -r;
        m * der(vy) == -Cf * vy / vX - m * vx * r;
    }
}

fn main() {}
