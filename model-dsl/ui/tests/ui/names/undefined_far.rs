// An undefined name far from every declared name is reported at its use, without a suggestion.

model_dsl::model! {
    pub model Car {
        params { m, Cf, vx }
        speed vx;
        states { vy, r }

        der(r) == -r;
        m * der(vy) == -Cf * vy / vx - m * vx * r + aerodynamic_drag;
    }
}

fn main() {}
