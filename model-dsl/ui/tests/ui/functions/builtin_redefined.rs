// A user `fn` named like a built-in function is reported at its name.

model_dsl::model! {
    pub model Pendulum {
        params { g, l }
        states { phi, omega }

        fn sin(x) { x }

        der(phi) == omega;
        l * der(omega) == -g * sin(phi);
    }
}

fn main() {}
